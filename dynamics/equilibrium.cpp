// Compliant equilibrium on KINSOL: the only translation unit that includes KINSOL.
#include "dynamics/equilibrium.h"

#include <fmt/format.h>
#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>

#include "dynamics/servo_model.h"
#include "geometry/units.h"

namespace stewie::dynamics {
namespace {
using Eigen::Vector3d;

// Residuals are torques scaled by the stall torque. 1e-12 of stall is ~2.5e-13 N m: the
// kernel's own round-off on O(0.1 N m) torques.
constexpr double kScaledResidualTolerance = 1e-12;

struct Problem {
  const Kinematics& kin;
  const MovingMasses& masses;
  Vector3d command, gravity, plate_force;
  PlatePose warm;
  // The torque each servo must hold at servo angles q (rigid statics), or false when the loops
  // cannot be closed there.
  bool needed_torque(const Vector3d& q, Vector3d* tau, Configuration* config) {
    PlatePose p = warm;
    if (!kin.solve_plate(q, &p)) return false;
    warm = p;
    const Configuration c = kin.complete(q, p);
    const BodyPoses poses = kin.body_poses(c);
    *tau = solve_reactions(JointGeometry::of(kin, c), static_loads(masses, poses, gravity, plate_force)).servo_torque_Nm;
    if (config) *config = c;
    return tau->allFinite();
  }
  Vector3d residual(const Vector3d& q, const Vector3d& needed) const {
    Vector3d r;
    for (int i = 0; i < kNumLegs; ++i) r[i] = servo_torque(kin.robot().servo, command[i], q[i], 0.0).torque_Nm - needed[i];
    return r / kin.robot().servo.stall_torque_Nm;
  }
};

struct KinsolResult {
  Vector3d q;
  int flag = 0;
  long iterations = 0;
};

int kinsol_residual(N_Vector u, N_Vector f, void* user);

// One Newton solve with a line search from `start`.
KinsolResult run_kinsol(Problem* p, const Vector3d& start, double tolerance) {
  SUNContext ctx = nullptr;
  SUNContext_Create(nullptr, &ctx);
  N_Vector u = N_VNew_Serial(3, ctx), scale = N_VNew_Serial(3, ctx);
  for (int i = 0; i < 3; ++i) NV_Ith_S(u, i) = start[i];
  N_VConst(1.0, scale);
  SUNMatrix J = SUNDenseMatrix(3, 3, ctx);
  SUNLinearSolver ls = SUNLinSol_Dense(u, J, ctx);
  void* mem = KINCreate(ctx);
  KINInit(mem, kinsol_residual, u);
  KINSetUserData(mem, p);
  KINSetLinearSolver(mem, ls, J);
  KINSetErrHandlerFn(mem, [](int, const char*, const char*, char*, void*) {}, nullptr);  // we report failures ourselves
  KINSetFuncNormTol(mem, tolerance);
  KINSetScaledStepTol(mem, 1e-15);
  KINSetNumMaxIters(mem, 100);
  KinsolResult r;
  r.flag = KINSol(mem, u, KIN_LINESEARCH, scale, scale);
  KINGetNumNonlinSolvIters(mem, &r.iterations);
  r.q = Vector3d(NV_Ith_S(u, 0), NV_Ith_S(u, 1), NV_Ith_S(u, 2));
  KINFree(&mem);
  SUNLinSolFree(ls);
  SUNMatDestroy(J);
  N_VDestroy(u);
  N_VDestroy(scale);
  SUNContext_Free(&ctx);
  return r;
}

int kinsol_residual(N_Vector u, N_Vector f, void* user) {
  auto* p = static_cast<Problem*>(user);
  const double* x = N_VGetArrayPointer(u);
  const Vector3d q(x[0], x[1], x[2]);
  Vector3d needed;
  if (!p->needed_torque(q, &needed, nullptr)) return 1;  // recoverable: the line search backs off
  const Vector3d r = p->residual(q, needed);
  double* out = N_VGetArrayPointer(f);
  for (int i = 0; i < 3; ++i) out[i] = r[i];
  return 0;
}
}  // namespace

EquilibriumResult solve_compliant_equilibrium(const Kinematics& kin, const MovingMasses& masses,
                                              const Vector3d& command, const Vector3d& gravity,
                                              const Vector3d& plate_force) {
  const Robot& robot = kin.robot();
  const ServoSpec& servo = robot.servo;
  EquilibriumResult out;
  PlatePose warm = kin.home();
  if (!kin.solve_plate(command, &warm)) {
    out.why = "the commanded servo angles cannot be assembled";
    return out;
  }
  Problem p{kin, masses, command, gravity, plate_force, warm};
  Vector3d needed0;
  if (!p.needed_torque(command, &needed0, nullptr)) {
    out.why = "the loops cannot be closed at the commanded pose";
    return out;
  }
  // Newton starts from the linear estimate: each servo deflects by its torque over its gain,
  // plus half its dead zone. An overpowered servo may still come to rest far from its command,
  // back-driven to where the load needs no more than its stall torque: further starts look
  // there, each one further along the load's direction.
  const double half_zone = 0.5 * (servo.deadband_rad() + servo.backlash_rad);
  Vector3d q0, push;
  for (int i = 0; i < kNumLegs; ++i) {
    const double t = std::clamp(needed0[i], -servo.stall_torque_Nm, servo.stall_torque_Nm);
    q0[i] = command[i] - t / servo.position_gain_Nm_per_rad - (t > 0 ? half_zone : t < 0 ? -half_zone : 0.0);
    push[i] = needed0[i] > 0 ? -1.0 : 1.0;
  }
  // A stiff servo amplifies the round-off of the angles (~1e-16 rad) by its gain: the residual
  // cannot go below that.
  const double tolerance = std::max(kScaledResidualTolerance, 64e-16 * servo.position_gain_Nm_per_rad / servo.stall_torque_Nm);
  Vector3d q = q0;
  bool converged = false;
  for (const double extra_deg : {0.0, 10.0, 20.0, 35.0, 50.0, 70.0}) {
    Vector3d start = q0 + units::deg_to_rad(extra_deg) * push;
    p.warm = kin.home();
    const KinsolResult k = run_kinsol(&p, start, tolerance);
    out.iterations += k.iterations;
    q = k.q;
    // Only within the servo's mechanical range (the pulses' full sweep, +-90 deg for the SG-90):
    // Newton can otherwise wander to the crank's next turn.
    if ((q.cwiseAbs().array() > 0.5 * servo.pwm_range_rad).any()) continue;
    Vector3d needed;
    if (!p.needed_torque(q, &needed, nullptr)) continue;
    const double r_max = p.residual(q, needed).cwiseAbs().maxCoeff();
    // Converged: KINSOL says so, or its line search stalled at round-off.
    if ((k.flag >= 0 && r_max < 1e3 * tolerance) || r_max < 10.0 * tolerance) {
      converged = true;
      break;
    }
  }

  // Which servos cannot hold their command: what the rigid statics needs against the stall.
  std::string legs, torques;
  for (int i = 0; i < kNumLegs; ++i) {
    if (std::abs(needed0[i]) > servo.stall_torque_Nm) {
      legs += (legs.empty() ? "" : ", ") + robot.legs[i].name;
      torques += fmt::format("{}{:.4f}", torques.empty() ? "" : ", ", needed0[i]);
    }
  }
  const std::string overpowered =
      legs.empty() ? "" : fmt::format("{} need{} {} N m at the commanded pose, above the {:.4f} N m stall", legs,
                                      legs.find(',') == std::string::npos ? "s" : "", torques, servo.stall_torque_Nm);
  if (!converged) {
    out.why = fmt::format("{}: no equilibrium within the servos' mechanical range (+-{:.0f} deg)",
                          overpowered.empty() ? "KINSOL found no equilibrium" : overpowered,
                          units::rad_to_deg(0.5 * servo.pwm_range_rad));
    return out;
  }
  Vector3d needed;
  Configuration config;
  p.needed_torque(q, &needed, &config);
  // A servo at its stall torque at rest is not holding its command: it has been back-driven.
  for (int i = 0; i < kNumLegs; ++i) {
    if (servo_torque(servo, command[i], q[i], 0.0).saturated) {
      out.back_driven = true;
      out.config = config;
      out.why = fmt::format("{}; back-driven, {} comes to rest only at {:.1f} deg, {:.1f} deg from its command{}",
                            overpowered.empty() ? robot.legs[i].name + " saturates at its stall torque" : overpowered,
                            robot.legs[i].name, units::rad_to_deg(q[i]), units::rad_to_deg(q[i] - command[i]),
                            kin.check_travel(q).empty() ? "" : ", beyond its travel");
      return out;
    }
  }
  const std::string travel = kin.check_travel(q);
  if (!travel.empty()) {
    out.why = "the deflected pose is beyond the servo travel: " + travel;
    return out;
  }
  out.ok = true;
  out.config = config;
  for (int i = 0; i < kNumLegs; ++i) out.servo_torque_Nm[i] = servo_torque(servo, command[i], q[i], 0.0).torque_Nm;
  out.residual_Nm = p.residual(q, needed).cwiseAbs().maxCoeff() * servo.stall_torque_Nm;
  return out;
}

}  // namespace stewie::dynamics
