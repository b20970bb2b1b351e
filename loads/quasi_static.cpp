#include "loads/quasi_static.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace stewie::loads {
namespace {
using dynamics::JointType;

// Below this sigma_min/sigma_max the locked mechanism is singular: the plate could move with
// the servos held and the reactions are unbounded. Well-conditioned poses of STEWIE sit near
// 0.1; 1e-8 leaves room for poses that are merely poor, which show as large forces.
constexpr double kSingularConditioning = 1e-8;
// Loop closure from the kinematics is at round-off (~1e-15 m); 1e-9 m flags a real failure.
constexpr double kMaxConstraintError_m = 1e-9;
}  // namespace

// Sizing (Outcome::sizing). At a fixed pose the statics are linear in the loads, so each servo
// torque and the resultant on the plate are affine in a point payload m at the plate point:
// tau_i(m) = a_i + b_i m, R(m) = u + m v. Two solves (m = 0 and 1 kg, the case's other loads
// kept) give them; the largest m with every margin >= 0 is then solved, not searched:
//   servo:     fos |a_i + b_i m| <= stall  ->  m <= (stall / fos - sign(b_i) a_i) / |b_i|
//   capacity:  fos |u + m v| <= rated       ->  the larger root of a quadratic.
namespace {
Sizing size(const dynamics::Plant& plant, const QuasiStaticOutcome& out, const QuasiStaticCase& c,
            const dynamics::StaticSolution& sol) {
  const dynamics::Robot& robot = plant.robot();
  const double fos = c.factor_of_safety;
  Sizing s;
  double worst = 0.0;
  for (int i = 0; i < dynamics::kNumLegs; ++i) worst = std::max(worst, std::abs(sol.servo_torque_Nm[i]));
  s.servo_torque_needed_Nm = fos * worst;

  auto solve_with = [&](double m_kg, Eigen::Vector3d* tau, Eigen::Vector3d* resultant) {
    dynamics::StaticLoad load;
    load.gravity_B_mps2 = c.gravity_B_mps2;
    load.plate_force_B_N = c.plate_force_B_N;
    load.payload = dynamics::Payload::point(m_kg);
    const dynamics::StaticSolution r = plant.simbody().solve_static(out.config, load);
    *tau = r.servo_torque_Nm;
    resultant->setZero();
    for (const auto& j : r.joints)
      if (dynamics::joint_type(j.id) == JointType::kBall) *resultant += j.force_B_N;
  };
  Eigen::Vector3d a, tau1, u, r1;
  solve_with(0.0, &a, &u);
  solve_with(1.0, &tau1, &r1);
  const Eigen::Vector3d b = tau1 - a, v = r1 - u;

  double m_max = std::numeric_limits<double>::infinity();
  std::string by = "nothing (the payload does not load the servos or the plate)";
  const double T = robot.servo.stall_torque_Nm / fos;
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    if (std::abs(a[i]) > T) {
      s.max_payload_limited_by = "servo " + robot.legs[i].name + " fails with no payload";
      return s;
    }
    if (std::abs(b[i]) < 1e-15) continue;
    const double m = (T - (b[i] > 0 ? a[i] : -a[i])) / std::abs(b[i]);
    if (m < m_max) m_max = m, by = "servo " + robot.legs[i].name;
  }
  const double K = robot.capacity_N / fos;
  if (u.norm() > K) {
    s.max_payload_limited_by = "capacity: fails with no payload";
    return s;
  }
  const double vv = v.squaredNorm(), uv = u.dot(v);
  if (vv > 1e-30) {
    const double m = (-uv + std::sqrt(std::max(uv * uv - vv * (u.squaredNorm() - K * K), 0.0))) / vv;
    if (m < m_max) m_max = m, by = "capacity";
  }
  if (std::isfinite(m_max)) s.max_payload_kg = m_max;
  s.max_payload_limited_by = by;
  return s;
}
}  // namespace

dynamics::KinematicsResult resolve_pose(const dynamics::Kinematics& kin, const PoseSpec& pose) {
  if (pose.kind == PoseSpec::Kind::kServoAngles) return kin.forward(pose.servo_rad);
  return kin.inverse(pose.roll_rad, pose.pitch_rad, pose.heave_m);
}

const ServoMargin& QuasiStaticOutcome::weakest_servo() const {
  return *std::min_element(servos.begin(), servos.end(), [](const auto& a, const auto& b) { return a.margin < b.margin; });
}

const dynamics::JointReaction& QuasiStaticOutcome::most_loaded_joint() const {
  return *std::max_element(joints.begin(), joints.end(),
                           [](const auto& a, const auto& b) { return a.force_B_N.norm() < b.force_B_N.norm(); });
}

QuasiStaticOutcome evaluate(const dynamics::Plant& plant, const QuasiStaticCase& c) {
  QuasiStaticOutcome out;
  out.robot = &plant.robot();
  out.name = c.name;
  out.type = "quasi_static";
  out.input = c;
  const dynamics::Robot& robot = plant.robot();
  const dynamics::Kinematics& kin = plant.kinematics();
  auto error = [&](const std::string& why) {
    out.verdict = Verdict::kError;
    out.error = fmt::format("case '{}': {}", c.name, why);
    out.headline = out.error;
    return out;
  };

  const dynamics::KinematicsResult pose = resolve_pose(kin, c.pose);
  if (!pose.ok) return error(pose.error);
  out.config = pose.config;
  auto singular = [&]() {
    out.checks.locked_conditioning = kin.locked_conditioning(out.config);
    return out.checks.locked_conditioning < kSingularConditioning;
  };
  const char* kSingular =
      "the pose is singular (conditioning {:.2e}): with the servos held the plate is not fixed, so the reactions are "
      "unbounded";
  if (singular()) return error(fmt::format(kSingular, out.checks.locked_conditioning));

  // Compliant: the servos hold the pose's angles as commands, and the plate sags.
  std::optional<dynamics::EquilibriumResult> eq;
  if (c.compliant) {
    eq = dynamics::solve_compliant_equilibrium(kin, dynamics::MovingMasses::of(robot, c.payload), pose.config.servo_rad,
                                               c.gravity_B_mps2, c.plate_force_B_N);
    CompliantResult& cr = out.compliant.emplace();
    cr.equilibrium = eq->ok;
    cr.reason = eq->why;
    cr.commanded = pose.config;
    cr.iterations = eq->iterations;
    if (eq->ok || eq->back_driven) {
      cr.sag_m = pose.config.plate.p_BP_B.z() - eq->config.plate.p_BP_B.z();
      const double c_n = pose.config.plate.R_BP.col(2).dot(eq->config.plate.R_BP.col(2));
      cr.tilt_change_rad = std::acos(std::clamp(c_n, -1.0, 1.0));
    }
    if (eq->back_driven) cr.back_driven_rest = eq->config;
    if (eq->ok) {
      out.config = eq->config;
      if (singular()) return error(fmt::format(kSingular, out.checks.locked_conditioning));
    }
    // With no equilibrium the rigid answer at the commanded pose still shows what the servos
    // would have to hold, and their failing margins.
  }
  out.plate_rpy_rad = dynamics::rpy_from_rotation(out.config.plate.R_BP);

  dynamics::StaticLoad load;
  load.gravity_B_mps2 = c.gravity_B_mps2;
  load.plate_force_B_N = c.plate_force_B_N;
  load.payload = c.payload;
  const dynamics::StaticSolution sol = plant.simbody().solve_static(out.config, load);
  out.checks.constraint_error_m = sol.constraint_error_m;
  out.checks.plate_free_reaction_N = sol.plate_free_reaction.tail<3>().norm();
  if (sol.constraint_error_m > kMaxConstraintError_m) {
    return error(fmt::format("the mechanism does not close at this pose (loop error {:.3e} m)", sol.constraint_error_m));
  }
  for (const auto& j : sol.joints) {
    if (!j.force_B_N.allFinite() || !j.moment_B_Nm.allFinite()) return error("the static solution is not finite: the pose is singular");
  }
  out.joints.assign(sol.joints.begin(), sol.joints.end());

  // Equilibrium of the whole mechanism: the base (through the three servo joints) carries the
  // weight of every moving body, the payload and the plate force.
  const double m_moving = dynamics::moving_mass_kg(robot);
  const Eigen::Vector3d external = (m_moving + c.payload.mass_kg) * c.gravity_B_mps2 + c.plate_force_B_N;
  Eigen::Vector3d through_servos = Eigen::Vector3d::Zero();
  Eigen::Vector3d on_plate = Eigen::Vector3d::Zero();
  for (const auto& j : sol.joints) {
    const JointType t = dynamics::joint_type(j.id);
    if (t == JointType::kServo) through_servos += j.force_B_N;
    if (t == JointType::kBall) on_plate += j.force_B_N;
  }
  const double scale = std::max(external.norm(), 1e-12);
  out.checks.equilibrium_residual = (through_servos + external).norm() / scale;

  bool pass = !eq || eq->ok;
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    ServoMargin s;
    s.name = robot.legs[i].name;
    s.torque_Nm = sol.servo_torque_Nm[i];
    s.stall_torque_Nm = robot.servo.stall_torque_Nm;
    s.margin = margin_of_safety(s.stall_torque_Nm, c.factor_of_safety, std::abs(s.torque_Nm));
    if (eq && eq->ok) s.deflection_rad = out.config.servo_rad[i] - pose.config.servo_rad[i];
    pass = pass && s.margin >= 0.0;
    out.governing.consider("servo", s.name, s.margin);
    out.servos.push_back(s);
  }
  out.sizing = size(plant, out, c, sol);
  if (eq && eq->ok) out.checks.compliant_residual_Nm = (sol.servo_torque_Nm - eq->servo_torque_Nm).cwiseAbs().maxCoeff();
  out.capacity.allowable_N = robot.capacity_N;
  out.capacity.applied_N = on_plate.norm();
  out.capacity.margin = margin_of_safety(robot.capacity_N, c.factor_of_safety, out.capacity.applied_N);
  out.governing.consider("capacity", "plate", out.capacity.margin);
  pass = pass && out.capacity.margin >= 0.0;
  out.verdict = pass ? Verdict::kPass : Verdict::kFail;
  if (eq && !eq->ok) out.governing = {"compliant_equilibrium", "plate", out.governing.margin};
  const ServoMargin& w = out.weakest_servo();
  out.headline = fmt::format("worst servo {} {:.4f} N m (margin {:+.2f}), plate load {:.2f} N (margin {:+.2f}){}", w.name,
                             w.torque_Nm, w.margin, out.capacity.applied_N, out.capacity.margin,
                             eq ? (eq->ok ? fmt::format(", sag {:.3f} mm", out.compliant->sag_m * 1e3)
                                          : ", no compliant equilibrium: " + eq->why)
                                : "");
  return out;
}

std::unique_ptr<Outcome> QuasiStaticAnalysis::run(const RunContext& context) const {
  return std::make_unique<QuasiStaticOutcome>(evaluate(context.plant(), case_));
}

}  // namespace stewie::loads
