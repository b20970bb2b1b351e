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
  // plus half its dead zone.
  const double half_zone = 0.5 * (servo.deadband_rad() + servo.backlash_rad);
  Vector3d q0;
  for (int i = 0; i < kNumLegs; ++i) {
    const double t = std::clamp(needed0[i], -servo.stall_torque_Nm, servo.stall_torque_Nm);
    q0[i] = command[i] - t / servo.position_gain_Nm_per_rad - (t > 0 ? half_zone : t < 0 ? -half_zone : 0.0);
  }

  SUNContext ctx = nullptr;
  SUNContext_Create(nullptr, &ctx);
  N_Vector u = N_VNew_Serial(3, ctx), scale = N_VNew_Serial(3, ctx);
  for (int i = 0; i < 3; ++i) NV_Ith_S(u, i) = q0[i];
  N_VConst(1.0, scale);
  SUNMatrix J = SUNDenseMatrix(3, 3, ctx);
  SUNLinearSolver ls = SUNLinSol_Dense(u, J, ctx);
  void* mem = KINCreate(ctx);
  KINInit(mem, kinsol_residual, u);
  KINSetUserData(mem, &p);
  KINSetLinearSolver(mem, ls, J);
  // A stiff servo amplifies the round-off of the angles (~1e-16 rad) by its gain: the residual
  // cannot go below that.
  const double tolerance = std::max(kScaledResidualTolerance, 64e-16 * servo.position_gain_Nm_per_rad / servo.stall_torque_Nm);
  KINSetErrHandlerFn(mem, [](int, const char*, const char*, char*, void*) {}, nullptr);  // we report failures ourselves
  KINSetFuncNormTol(mem, tolerance);
  KINSetScaledStepTol(mem, 1e-15);
  KINSetNumMaxIters(mem, 100);
  const int flag = KINSol(mem, u, KIN_LINESEARCH, scale, scale);
  long iters = 0;
  KINGetNumNonlinSolvIters(mem, &iters);
  const Vector3d q(NV_Ith_S(u, 0), NV_Ith_S(u, 1), NV_Ith_S(u, 2));
  KINFree(&mem);
  SUNLinSolFree(ls);
  SUNMatDestroy(J);
  N_VDestroy(u);
  N_VDestroy(scale);
  SUNContext_Free(&ctx);
  out.iterations = iters;

  // Which servos cannot hold their command: what the rigid statics needs against the stall.
  std::string overpowered;
  for (int i = 0; i < kNumLegs; ++i) {
    if (std::abs(needed0[i]) > servo.stall_torque_Nm) {
      overpowered += fmt::format("{}{} needs {:.4f} N m at its command, above its {:.4f} N m stall",
                                 overpowered.empty() ? "" : "; ", robot.legs[i].name, needed0[i], servo.stall_torque_Nm);
    }
  }
  Vector3d needed;
  Configuration config;
  const bool closed = p.needed_torque(q, &needed, &config);
  const Vector3d r = closed ? p.residual(q, needed) : Vector3d::Constant(INFINITY);
  // Converged: KINSOL says so, or its line search stalled at round-off.
  const double r_max = r.cwiseAbs().maxCoeff();
  const bool converged = (flag >= 0 && r_max < 1e3 * tolerance) || r_max < 10.0 * tolerance;
  if (!converged) {
    out.why = overpowered.empty()
                  ? fmt::format("KINSOL found no equilibrium (flag {}, residual {:.2e} of stall)", flag, r.cwiseAbs().maxCoeff())
                  : overpowered + ": no equilibrium holds it";
    return out;
  }
  // A servo at its stall torque at rest is not holding its command: it has been back-driven.
  for (int i = 0; i < kNumLegs; ++i) {
    if (servo_torque(servo, command[i], q[i], 0.0).saturated) {
      out.why = fmt::format("{}; it is back-driven and comes to rest only at {:.1f} deg, {:.1f} deg from its command",
                            overpowered.empty() ? robot.legs[i].name + " saturates at its stall torque" : overpowered,
                            units::rad_to_deg(q[i]), units::rad_to_deg(q[i] - command[i]));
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
  out.residual_Nm = r.cwiseAbs().maxCoeff() * servo.stall_torque_Nm;
  return out;
}

}  // namespace stewie::dynamics
