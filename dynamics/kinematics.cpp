#include "dynamics/kinematics.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

#include "geometry/units.h"

namespace stewie::dynamics {
namespace {
using Eigen::Matrix3d;
using Eigen::Vector3d;
using units::rad_to_deg;

Matrix3d skew_exp(const Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-300) return Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

constexpr int kMaxNewtonIterations = 50;
constexpr double kNewtonTolerance_m = 1e-14;  // residuals are lengths; 1e-14 m is ~1e-12 relative
}  // namespace

Matrix3d rotation_from_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Vector3d::UnitX()))
      .toRotationMatrix();
}

Vector3d rpy_from_rotation(const Matrix3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

Kinematics::Kinematics(const Robot& robot) : robot_(robot) {
  // Pick, per leg, the elbow branch that puts the home crank angle nearest 0: the assembly
  // mode of the drawn robot. Then find the home pose by forward kinematics.
  const double r = robot_.crank_length_m, L = robot_.rod_length_m;
  double z_guess = 0.0;
  for (int i = 0; i < kNumLegs; ++i) {
    const auto& leg = robot_.legs[i];
    const Vector3d horizontal = leg.p_PBall_P - (leg.p_BS_B + r * leg.crank_zero_B);
    const double reach2 = L * L - horizontal.head<2>().squaredNorm();
    if (reach2 <= 0.0) {
      throw std::runtime_error(fmt::format(
          "{}: {} cannot be assembled at home: the ball centre is {:.2f} mm sideways from the "
          "crank tip, more than the {:.2f} mm rod",
          robot_.source_file, leg.name, units::m_to_mm(std::sqrt(horizontal.head<2>().squaredNorm())),
          units::m_to_mm(L)));
    }
    z_guess += (leg.p_BS_B.z() + std::sqrt(reach2) - leg.p_PBall_P.z()) / kNumLegs;
  }
  home_.plate.p_BP_B = Vector3d(0, 0, z_guess);
  // Branch choice at the guessed home pose.
  for (int i = 0; i < kNumLegs; ++i) {
    const auto& leg = robot_.legs[i];
    const Vector3d v = ball_point_B(i, home_.plate) - leg.p_BS_B;
    const double rho = v.dot(leg.crank_zero_B), h = v.dot(crank_up_B(i));
    const double D = std::hypot(rho, h);
    const double k = (rho * rho + h * h + r * r - L * L) / (2.0 * r);
    const double phi = std::atan2(h, rho), a = std::acos(std::clamp(k / D, -1.0, 1.0));
    branch_sign_[i] = std::abs(phi - a) <= std::abs(phi + a) ? -1.0 : 1.0;
  }
  const KinematicsResult fk = forward(Vector3d::Zero());
  if (!fk.ok) {
    throw std::runtime_error(
        fmt::format("{}: the robot cannot be assembled at home: {}", robot_.source_file, fk.error));
  }
  home_ = fk.config;
}

Vector3d Kinematics::crank_up_B(int leg) const {
  return robot_.legs[leg].axis_B.cross(robot_.legs[leg].crank_zero_B);
}

Vector3d Kinematics::elbow_point_B(int leg, double servo_rad) const {
  const auto& l = robot_.legs[leg];
  return l.p_BS_B + robot_.crank_length_m *
                        (std::cos(servo_rad) * l.crank_zero_B + std::sin(servo_rad) * crank_up_B(leg));
}

Vector3d Kinematics::ball_point_B(int leg, const PlatePose& plate) const {
  return plate.p_BP_B + plate.R_BP * robot_.legs[leg].p_PBall_P;
}

double Kinematics::elbow_angle(int leg, double servo_rad, const Vector3d& ball_B) const {
  const auto& l = robot_.legs[leg];
  const Vector3d c = std::cos(servo_rad) * l.crank_zero_B + std::sin(servo_rad) * crank_up_B(leg);
  const Vector3d d = (ball_B - elbow_point_B(leg, servo_rad)).normalized();
  return std::atan2(c.cross(d).dot(l.axis_B), c.dot(d));
}

Configuration Kinematics::complete(const Vector3d& servo_rad, const PlatePose& plate) const {
  Configuration c;
  c.servo_rad = servo_rad;
  c.plate = plate;
  for (int i = 0; i < kNumLegs; ++i) c.elbow_rad[i] = elbow_angle(i, servo_rad[i], ball_point_B(i, plate));
  return c;
}

std::string Kinematics::check_travel(const Vector3d& servo_rad) const {
  const auto& s = robot_.servo;
  for (int i = 0; i < kNumLegs; ++i) {
    if (!(servo_rad[i] >= s.min_angle_rad && servo_rad[i] <= s.max_angle_rad)) {
      return fmt::format("{} servo angle {:.2f} deg is beyond its travel [{:.1f}, {:.1f}] deg",
                         robot_.legs[i].name, rad_to_deg(servo_rad[i]), rad_to_deg(s.min_angle_rad),
                         rad_to_deg(s.max_angle_rad));
    }
  }
  return {};
}

KinematicsResult Kinematics::inverse(double roll, double pitch, double heave_m) const {
  KinematicsResult out;
  const double r = robot_.crank_length_m, L = robot_.rod_length_m;
  // 1. Parasitic motion: x, y and yaw keep each ball centre in its leg plane.
  PlatePose plate;
  plate.p_BP_B = home().p_BP_B + Vector3d(0, 0, heave_m);
  double yaw = 0.0;
  bool converged = false;
  for (int it = 0; it < kMaxNewtonIterations && !converged; ++it) {
    plate.R_BP = rotation_from_rpy(roll, pitch, yaw);
    Vector3d res;
    Matrix3d J;
    for (int i = 0; i < kNumLegs; ++i) {
      const Vector3d n = leg_plane_normal(i);
      const Vector3d Rb = plate.R_BP * robot_.legs[i].p_PBall_P;
      res[i] = n.dot(plate.p_BP_B + Rb - robot_.legs[i].p_BS_B);
      J.row(i) << n.x(), n.y(), n.dot(Vector3d::UnitZ().cross(Rb));
    }
    const Vector3d step = J.fullPivLu().solve(-res);
    if (!step.allFinite()) break;
    plate.p_BP_B.x() += step[0];
    plate.p_BP_B.y() += step[1];
    yaw += step[2];
    converged = res.cwiseAbs().maxCoeff() < kNewtonTolerance_m && step.cwiseAbs().maxCoeff() < 1e-13;
  }
  plate.R_BP = rotation_from_rpy(roll, pitch, yaw);
  if (!converged) {
    out.error = "the plate's parasitic x, y and yaw did not converge: the pose is far outside the workspace";
    return out;
  }
  // 2. Each leg in its own plane: a crank of length r and a rod of length L reach the ball.
  Vector3d servo;
  for (int i = 0; i < kNumLegs; ++i) {
    const auto& leg = robot_.legs[i];
    const Vector3d v = ball_point_B(i, plate) - leg.p_BS_B;
    const double rho = v.dot(leg.crank_zero_B), h = v.dot(crank_up_B(i));
    const double D = std::hypot(rho, h);
    const double k = (rho * rho + h * h + r * r - L * L) / (2.0 * r);
    if (std::abs(k) > D) {
      out.error = fmt::format(
          "{} cannot reach: its ball centre is {:.2f} mm from the servo axis, but a {:.1f} mm crank "
          "and a {:.1f} mm rod reach only {:.2f} to {:.2f} mm",
          leg.name, units::m_to_mm(D), units::m_to_mm(r), units::m_to_mm(L),
          units::m_to_mm(std::abs(L - r)), units::m_to_mm(L + r));
      return out;
    }
    servo[i] = std::atan2(h, rho) + branch_sign_[i] * std::acos(k / D);
    servo[i] = std::remainder(servo[i], 2.0 * units::kPi);
  }
  out.config = complete(servo, plate);
  out.error = check_travel(servo);
  out.ok = out.error.empty();
  return out;
}

bool Kinematics::solve_plate(const Vector3d& servo_rad, PlatePose* plate_io) const {
  const double L = robot_.rod_length_m;
  PlatePose& plate = *plate_io;
  Vector3d elbow[kNumLegs];
  for (int i = 0; i < kNumLegs; ++i) elbow[i] = elbow_point_B(i, servo_rad[i]);
  for (int it = 0; it < kMaxNewtonIterations; ++it) {
    // Residuals: ball in leg plane (3) and rod length (3), both in metres.
    Eigen::Matrix<double, 6, 1> res;
    Eigen::Matrix<double, 6, 6> J;
    for (int i = 0; i < kNumLegs; ++i) {
      const Vector3d n = leg_plane_normal(i);
      const Vector3d Rb = plate.R_BP * robot_.legs[i].p_PBall_P;
      const Vector3d d = plate.p_BP_B + Rb - elbow[i];
      res[i] = n.dot(plate.p_BP_B + Rb - robot_.legs[i].p_BS_B);
      res[3 + i] = (d.squaredNorm() - L * L) / (2.0 * L);
      J.row(i) << n.transpose(), Rb.cross(n).transpose();
      J.row(3 + i) << d.transpose() / L, Rb.cross(d).transpose() / L;
    }
    const Eigen::Matrix<double, 6, 1> step = J.partialPivLu().solve(-res);
    if (!step.allFinite()) return false;
    plate.p_BP_B += step.head<3>();
    plate.R_BP = skew_exp(step.tail<3>()) * plate.R_BP;
    if (res.cwiseAbs().maxCoeff() < kNewtonTolerance_m && step.cwiseAbs().maxCoeff() < 1e-13) {
      // Re-orthonormalise the accumulated rotation.
      plate.R_BP = Eigen::Quaterniond(plate.R_BP).normalized().toRotationMatrix();
      return true;
    }
  }
  return false;
}

KinematicsResult Kinematics::forward(const Vector3d& servo_rad) const {
  KinematicsResult out;
  PlatePose plate = home_.plate;
  if (!solve_plate(servo_rad, &plate)) {
    out.error = fmt::format(
        "forward kinematics did not converge for servo angles [{:.2f}, {:.2f}, {:.2f}] deg: "
        "the mechanism cannot be assembled there",
        rad_to_deg(servo_rad[0]), rad_to_deg(servo_rad[1]), rad_to_deg(servo_rad[2]));
    return out;
  }
  out.config = complete(servo_rad, plate);
  out.error = check_travel(servo_rad);
  out.ok = out.error.empty();
  return out;
}

BodyPoses Kinematics::body_poses(const Configuration& c) const {
  BodyPoses poses;
  auto frame = [](const Vector3d& origin, const Vector3d& x, const Vector3d& z) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear().col(0) = x;
    X.linear().col(1) = z.cross(x);
    X.linear().col(2) = z;
    X.translation() = origin;
    return X;
  };
  for (int i = 0; i < kNumLegs; ++i) {
    const auto& leg = robot_.legs[i];
    const Vector3d elbow = elbow_point_B(i, c.servo_rad[i]);
    poses.X_BC[i] = frame(leg.p_BS_B, (elbow - leg.p_BS_B).normalized(), leg.axis_B);
    poses.X_BR[i] = frame(elbow, (ball_point_B(i, c.plate) - elbow).normalized(), leg.axis_B);
  }
  poses.X_BP = Eigen::Isometry3d::Identity();
  poses.X_BP.linear() = c.plate.R_BP;
  poses.X_BP.translation() = c.plate.p_BP_B;
  return poses;
}

std::vector<PlacedPart> place_parts(const Robot& robot, const BodyPoses& poses) {
  std::vector<PlacedPart> out;
  auto add = [&](const geometry::Body& body, BodyKind kind, int leg) {
    const std::string prefix = (leg >= 0 ? robot.legs[leg].name + "." : std::string()) + body.name + ".";
    for (const auto& p : body.parts) out.push_back({prefix + p.name, kind, leg, &body, &p, poses.of(kind, leg) * p.X_BS});
  };
  add(robot.base, BodyKind::kBase, -1);
  add(robot.plate, BodyKind::kPlate, -1);
  for (int i = 0; i < kNumLegs; ++i) {
    add(robot.crank, BodyKind::kCrank, i);
    add(robot.rod, BodyKind::kRod, i);
  }
  return out;
}

double Kinematics::locked_conditioning(const Configuration& config) const {
  const double scale = robot_.legs[0].p_PBall_P.head<2>().norm();
  Eigen::Matrix<double, 6, 6> J;
  for (int i = 0; i < kNumLegs; ++i) {
    const Vector3d n = leg_plane_normal(i);
    const Vector3d Rb = config.plate.R_BP * robot_.legs[i].p_PBall_P;
    const Vector3d d = (ball_point_B(i, config.plate) - elbow_point_B(i, config.servo_rad[i]))
                           .normalized();
    J.row(i) << n.transpose(), Rb.cross(n).transpose() / scale;
    J.row(3 + i) << d.transpose(), Rb.cross(d).transpose() / scale;
  }
  const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd(J);
  return svd.singularValues()(5) / svd.singularValues()(0);
}

}  // namespace stewie::dynamics
