#include "dynamics/reduced_model.h"

#include <Eigen/Dense>
#include <cmath>

#include "geometry/skew.h"

namespace stewie::dynamics {
namespace {
using Eigen::Matrix3d;
using Eigen::Vector3d;

using geometry::skew;

// A body frame with x along x_dir and z along z_dir (orthonormal inputs).
Matrix3d frame(const Vector3d& x_dir, const Vector3d& z_dir) {
  Matrix3d R;
  R.col(0) = x_dir;
  R.col(1) = z_dir.cross(x_dir);
  R.col(2) = z_dir;
  return R;
}

Matrix3d skew_exp(const Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-300) return Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

// Newton on the closure: residuals in metres (and m^2 / L for the rod lengths); 1e-14 m is
// ~1e-12 of the robot's size, as in Kinematics.
constexpr int kMaxNewtonIterations = 50;
constexpr double kNewtonTolerance_m = 1e-14;

void set_mass(BodyKinematics* b, const geometry::MassProperties& mp, const Matrix3d& R, const Vector3d& origin) {
  b->mass_kg = mp.mass_kg;
  b->p_Bcm_B = origin + R * mp.p_BoBcm_B;
  b->I_cm_B = R * mp.I_Bcm_B * R.transpose();
}
}  // namespace

ReducedModel::ReducedModel(const Robot& robot) : kin_(robot) {}

bool ReducedModel::evaluate(const MovingMasses& masses, const Vector3d& q, const Vector3d& qd, PlatePose* plate,
                            MechanismKinematics* out, bool predict) const {
  const Robot& r = robot();
  MechanismKinematics& k = *out;
  // A first-order predictor from the previous evaluation (same out): the plate moves by J_P dq.
  if (predict && k.valid) {
    const Eigen::Matrix<double, 6, 1> dx = k.J_P * (q - k.config.servo_rad);
    plate->p_BP_B = k.config.plate.p_BP_B + dx.head<3>();
    plate->R_BP = skew_exp(dx.tail<3>()) * k.config.plate.R_BP;
  }
  k.valid = false;

  // Per leg: crank direction u, elbow E, its tangent t = dE/dq.
  Vector3d u[kNumLegs], E[kNumLegs], t[kNumLegs], rho[kNumLegs], d[kNumLegs];
  for (int i = 0; i < kNumLegs; ++i) {
    const Leg& leg = r.legs[i];
    const Vector3d up = leg.axis_B.cross(leg.crank_zero_B);
    u[i] = std::cos(q[i]) * leg.crank_zero_B + std::sin(q[i]) * up;
    E[i] = leg.p_BS_B + r.crank_length_m * u[i];
    t[i] = r.crank_length_m * leg.axis_B.cross(u[i]);
  }
  // The plate pose by Newton on the closure equations (the ball in its leg plane; |d|^2 / 2 =
  // L^2 / 2). The same Jacobian A, factorised once at the converged pose, then gives the
  // velocities: A [v_P; w_P] = B qdot.
  const double L = r.rod_length_m;
  Eigen::Matrix<double, 6, 6> A;
  Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> lu;
  bool converged = false;
  for (int it = 0; it < kMaxNewtonIterations && !converged; ++it) {
    Eigen::Matrix<double, 6, 1> res;
    for (int i = 0; i < kNumLegs; ++i) {
      const Leg& leg = r.legs[i];
      rho[i] = plate->R_BP * leg.p_PBall_P;
      d[i] = plate->p_BP_B + rho[i] - E[i];
      res[i] = leg.axis_B.dot(plate->p_BP_B + rho[i] - leg.p_BS_B);
      res[3 + i] = 0.5 * (d[i].squaredNorm() - L * L);
      A.row(i) << leg.axis_B.transpose(), rho[i].cross(leg.axis_B).transpose();
      A.row(3 + i) << d[i].transpose(), rho[i].cross(d[i]).transpose();
    }
    lu.compute(A);
    if (res.head<3>().cwiseAbs().maxCoeff() < kNewtonTolerance_m && res.tail<3>().cwiseAbs().maxCoeff() < kNewtonTolerance_m * L) {
      converged = true;
      break;
    }
    const Eigen::Matrix<double, 6, 1> step = lu.solve(-res);
    if (!step.allFinite()) return false;
    plate->p_BP_B += step.head<3>();
    plate->R_BP = skew_exp(step.tail<3>()) * plate->R_BP;
  }
  if (!converged) return false;
  plate->R_BP = Eigen::Quaterniond(plate->R_BP).normalized().toRotationMatrix();
  k.config.servo_rad = q;
  k.config.plate = *plate;
  k.qdot = qd;
  k.rotor_inertia_kgm2 = masses.rotor_inertia_kgm2;
  const Vector3d& p = plate->p_BP_B;
  const Matrix3d& R_BP = plate->R_BP;
  // B has one entry per column, B(3 + i, i) = d_i . t_i: each column of J_P is a column of
  // A^-1 scaled (vector solves: Eigen's small matrix solves take its general blocked path).
  for (int i = 0; i < kNumLegs; ++i) {
    Eigen::Matrix<double, 6, 1> e = Eigen::Matrix<double, 6, 1>::Zero();
    e[3 + i] = d[i].dot(t[i]);
    k.J_P.col(i) = lu.solve(e);
  }
  const Eigen::Matrix<double, 6, 1> V = k.J_P * qd;
  const Vector3d v = V.head<3>(), w = V.tail<3>();

  // Plate accelerations at qddot = 0, from the second derivative of the closure equations.
  Eigen::Matrix<double, 6, 1> c;
  for (int i = 0; i < kNumLegs; ++i) {
    const Vector3d centripetal = w.cross(w.cross(rho[i]));
    const Vector3d d_dot = v + w.cross(rho[i]) - t[i] * qd[i];
    c[i] = -r.legs[i].axis_B.dot(centripetal);
    c[3 + i] = -qd[i] * qd[i] * d[i].dot(E[i] - r.legs[i].p_BS_B) - d[i].dot(centripetal) - d_dot.squaredNorm();
  }
  k.c_P = lu.solve(c);
  k.valid = true;
  const Vector3d a_P = k.c_P.head<3>(), alpha_P = k.c_P.tail<3>();

  // The plate with its payload.
  {
    BodyKinematics& b = k.plate;
    set_mass(&b, masses.plate_and_payload, R_BP, p);
    const Vector3d s = b.p_Bcm_B - p;
    b.Jw = k.J_P.bottomRows<3>();
    b.Jv = k.J_P.topRows<3>() - skew(s) * b.Jw;
    b.w = w;
    b.v = v + w.cross(s);
    b.cw = alpha_P;
    b.cv = a_P + alpha_P.cross(s) + w.cross(w.cross(s));
  }
  for (int i = 0; i < kNumLegs; ++i) {
    const Leg& leg = r.legs[i];
    const Vector3d& a = leg.axis_B;
    // Crank: turns about its axis through S.
    {
      BodyKinematics& b = k.crank[i];
      set_mass(&b, masses.crank, frame(u[i], a), leg.p_BS_B);
      const Vector3d s = b.p_Bcm_B - leg.p_BS_B;
      b.Jw.setZero();
      b.Jv.setZero();
      b.Jw.col(i) = a;
      b.Jv.col(i) = a.cross(s);
      b.w = qd[i] * a;
      b.v = b.w.cross(s);
      b.cw.setZero();
      b.cv = b.w.cross(b.w.cross(s));
    }
    // Rod: moves in the leg plane; its rate from d x d_dot = phi_dot L^2 a.
    {
      BodyKinematics& b = k.rod[i];
      const double L2 = r.rod_length_m * r.rod_length_m;
      set_mass(&b, masses.rod, frame(d[i] / r.rod_length_m, a), E[i]);
      const Vector3d s = b.p_Bcm_B - E[i];
      Matrix3d J_E = Matrix3d::Zero();
      J_E.col(i) = t[i];
      const Matrix3d J_ball = k.J_P.topRows<3>() - skew(rho[i]) * k.J_P.bottomRows<3>();
      const Eigen::RowVector3d g = a.transpose() * skew(d[i]) * (J_ball - J_E) / L2;
      b.Jw = a * g;
      b.Jv = J_E - skew(s) * b.Jw;
      b.w = b.Jw * qd;
      b.v = b.Jv * qd;
      const Vector3d a_ball = a_P + alpha_P.cross(rho[i]) + w.cross(w.cross(rho[i]));
      const Vector3d a_E = -qd[i] * qd[i] * (E[i] - leg.p_BS_B);
      b.cw = a * (a.dot(d[i].cross(a_ball - a_E)) / L2);
      b.cv = a_E + b.cw.cross(s) + b.w.cross(b.w.cross(s));
    }
  }
  return true;
}

void ReducedModel::complete_elbows(MechanismKinematics* k) const {
  k->config = kin_.complete(k->config.servo_rad, k->config.plate);
}

namespace {
// Calls f(body) for the seven moving bodies.
template <typename F>
void for_each_body(const MechanismKinematics& k, F&& f) {
  f(k.plate);
  for (int i = 0; i < kNumLegs; ++i) {
    f(k.crank[i]);
    f(k.rod[i]);
  }
}

// Absolute (inertial, in B) acceleration terms of a body that do not depend on qddot: its own
// bias plus the transport of the moving base.
struct Absolute {
  Vector3d a0, alpha0, w_abs;
};
Absolute absolute_bias(const BodyKinematics& b, const BaseState& base) {
  const Vector3d& W = base.w_B_radps;
  Absolute out;
  out.a0 = b.cv + base.f_B_mps2 + base.wdot_B_radps2.cross(b.p_Bcm_B) + W.cross(W.cross(b.p_Bcm_B)) + 2.0 * W.cross(b.v);
  out.alpha0 = b.cw + base.wdot_B_radps2 + W.cross(b.w);
  out.w_abs = W + b.w;
  return out;
}
}  // namespace

void ReducedModel::dynamics_terms(const MechanismKinematics& k, const BaseState& base, const Vector3d& plate_force,
                                  Matrix3d* M, Vector3d* h) const {
  M->setZero();
  h->setZero();
  for_each_body(k, [&](const BodyKinematics& b) {
    const Absolute abs = absolute_bias(b, base);
    *M += b.mass_kg * b.Jv.transpose() * b.Jv + b.Jw.transpose() * b.I_cm_B * b.Jw;
    *h -= b.Jv.transpose() * (b.mass_kg * abs.a0) +
          b.Jw.transpose() * (b.I_cm_B * abs.alpha0 + abs.w_abs.cross(b.I_cm_B * abs.w_abs));
  });
  // The rotors: armature on the servo coordinates (their reflected inertia about the servo
  // axis, driven by the servo angle relative to the base; the base's own rotation reaches a
  // motor divided by the gear ratio, and is left out as MuJoCo's armature leaves it out).
  M->diagonal().array() += k.rotor_inertia_kgm2;
  *h += k.J_P.topRows<3>().transpose() * plate_force;
}

Vector3d ReducedModel::accelerations(const MechanismKinematics& k, const BaseState& base, const Vector3d& tau,
                                     const Vector3d& plate_force) const {
  Matrix3d M;
  Vector3d h;
  dynamics_terms(k, base, plate_force, &M, &h);
  return M.llt().solve(tau + h);
}

MechanismLoads ReducedModel::inertial_loads(const MechanismKinematics& k, const BaseState& base, const Vector3d& qdd,
                                            const Vector3d& plate_force) const {
  auto load = [&](const BodyKinematics& b) {
    const Absolute abs = absolute_bias(b, base);
    const Vector3d a = b.Jv * qdd + abs.a0;
    const Vector3d alpha = b.Jw * qdd + abs.alpha0;
    BodyLoad l;
    l.p_B = b.p_Bcm_B;
    l.force_B_N = -b.mass_kg * a;
    l.moment_B_Nm = -(b.I_cm_B * alpha + abs.w_abs.cross(b.I_cm_B * abs.w_abs));
    return l;
  };
  MechanismLoads loads;
  loads.plate = load(k.plate);
  loads.plate.add_force_at(plate_force, k.config.plate.p_BP_B);
  for (int i = 0; i < kNumLegs; ++i) {
    loads.crank[i] = load(k.crank[i]);
    loads.rod[i] = load(k.rod[i]);
  }
  return loads;
}

PlateMotion ReducedModel::plate_motion(const MechanismKinematics& k, const BaseState& base, const Vector3d& qdd) const {
  PlateMotion m;
  const Eigen::Matrix<double, 6, 1> V = k.J_P * k.qdot;
  const Eigen::Matrix<double, 6, 1> Adot = k.J_P * qdd + k.c_P;
  m.v_BP_B = V.head<3>();
  m.w_BP_B = V.tail<3>();
  m.a_BP_B = Adot.head<3>();
  m.alpha_BP_B = Adot.tail<3>();
  m.w_abs_B = base.w_B_radps + m.w_BP_B;
  return m;
}

PlateMotion ReducedModel::predicted_motion(const MechanismKinematics& k, const Vector3d& q, const Vector3d& qd,
                                          const Vector3d& qdd, const BaseState& base, PlatePose* pose) const {
  const Eigen::Matrix<double, 6, 1> dx = k.J_P * (q - k.config.servo_rad);
  pose->p_BP_B = k.config.plate.p_BP_B + dx.head<3>();
  pose->R_BP = skew_exp(dx.tail<3>()) * k.config.plate.R_BP;
  PlateMotion m;
  const Eigen::Matrix<double, 6, 1> V = k.J_P * qd;
  const Eigen::Matrix<double, 6, 1> Adot = k.J_P * qdd + k.c_P;
  m.v_BP_B = V.head<3>();
  m.w_BP_B = V.tail<3>();
  m.a_BP_B = Adot.head<3>();
  m.alpha_BP_B = Adot.tail<3>();
  m.w_abs_B = base.w_B_radps + m.w_BP_B;
  return m;
}

double ReducedModel::kinetic_energy_J(const MechanismKinematics& k) const {
  double T = 0.0;
  for_each_body(k, [&](const BodyKinematics& b) { T += 0.5 * (b.mass_kg * b.v.squaredNorm() + b.w.dot(b.I_cm_B * b.w)); });
  return T + 0.5 * k.rotor_inertia_kgm2 * k.qdot.squaredNorm();
}

double ReducedModel::potential_energy_J(const MechanismKinematics& k, const Vector3d& f) const {
  double V = 0.0;
  for_each_body(k, [&](const BodyKinematics& b) { V += b.mass_kg * f.dot(b.p_Bcm_B); });
  return V;
}

}  // namespace stewie::dynamics
