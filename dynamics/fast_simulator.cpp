// The fast plant on CVODE: the only translation unit that includes CVODE.
#include "dynamics/fast_simulator.h"

#include <cvode/cvode.h>
#include <fmt/format.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <stdexcept>

#include "dynamics/servo_model.h"

namespace stewie::dynamics {
namespace {
using Eigen::Vector3d;

// CVODE stops after this many internal steps in one call: far more than any frame needs (a
// 20 ms frame takes tens), so reaching it means the plant has become pathologically stiff.
constexpr long kMaxStepsPerCall = 200000;

class FastSimulator final : public Simulator {
 public:
  FastSimulator(const ReducedModel& model, const SimSetup& setup)
      : model_(model),
        setup_(setup),
        masses_(MovingMasses::of(model.robot(), setup.payload)),
        frames_(model.robot().servo.frame_hz, setup.t0_s, setup.initial_command_rad),
        warm_(setup.initial.plate),
        t_(setup.t0_s) {
    if (!setup.base) throw std::invalid_argument("SimSetup.base is required");
    if (SUNContext_Create(nullptr, &ctx_) != 0) throw std::runtime_error("SUNContext_Create failed");
    y_ = N_VNew_Serial(6, ctx_);
    abstol_ = N_VNew_Serial(6, ctx_);
    double* y = N_VGetArrayPointer(y_);
    double* tol = N_VGetArrayPointer(abstol_);
    for (int i = 0; i < 3; ++i) {
      y[i] = setup.initial.servo_rad[i];
      y[3 + i] = setup.initial_rate_radps[i];
      tol[i] = setup.angle_tolerance_rad;
      tol[3 + i] = setup.angle_tolerance_rad / 1e-3;  // a rate error that moves the angle by it in 1 ms
    }
    cvode_ = CVodeCreate(CV_BDF, ctx_);
    A_ = SUNDenseMatrix(6, 6, ctx_);
    ls_ = SUNLinSol_Dense(y_, A_, ctx_);
    const char* failed = !cvode_ || !A_ || !ls_                                                ? "allocation"
                         : CVodeInit(cvode_, &FastSimulator::rhs, t_, y_) != CV_SUCCESS                 ? "CVodeInit"
                         : CVodeSetUserData(cvode_, this) != CV_SUCCESS                                 ? "CVodeSetUserData"
                         : CVodeSVtolerances(cvode_, setup.relative_tolerance, abstol_) != CV_SUCCESS   ? "CVodeSVtolerances"
                         : CVodeSetLinearSolver(cvode_, ls_, A_) != CV_SUCCESS                          ? "CVodeSetLinearSolver"
                         : CVodeSetMaxNumSteps(cvode_, kMaxStepsPerCall) != CV_SUCCESS                  ? "CVodeSetMaxNumSteps"
                         : CVodeSetErrHandlerFn(cvode_, [](int, const char*, const char*, char*, void*) {}, nullptr) != CV_SUCCESS
                             ? "CVodeSetErrHandlerFn"  // failures are reported by advance_to()
                                                                                                        : nullptr;
    if (failed) {
      release();
      throw std::runtime_error(std::string("CVODE could not be set up for the fast plant: ") + failed + " failed");
    }
  }
  ~FastSimulator() override { release(); }

  void set_command(const Vector3d& command) override { frames_.set_pending(command); }

  bool advance_to(double t_end) override {
    if (!error_.empty()) return false;
    while (t_ < t_end) {
      if (frames_.next_boundary_s() <= t_ + 1e-12) {
        // The integrator stands exactly on the boundary (it was its stop time): a new held
        // command is a discontinuity, so the BDF history restarts there.
        if (frames_.latch()) {
          steps_before_ += current_steps();  // a restart zeroes CVODE's counters
          if (CVodeReInit(cvode_, t_, y_) != CV_SUCCESS) return fail("CVodeReInit failed");
        }
        continue;
      }
      const double boundary = frames_.next_boundary_s();
      CVodeSetStopTime(cvode_, boundary);
      double t_ret = t_;
      const int flag = CVode(cvode_, std::min(t_end, boundary), y_, &t_ret, CV_NORMAL);
      if (flag < 0) {
        return fail(rhs_failed_ ? fmt::format("the mechanism cannot be closed at t = {:.4f} s: {}", t_ret, rhs_error_)
                                : fmt::format("CVODE failed at t = {:.4f} s (flag {})", t_ret, flag));
      }
      t_ = flag == CV_TSTOP_RETURN ? boundary : t_ret;
    }
    return true;
  }

  double time_s() const override { return t_; }
  const std::string& error() const override { return error_; }
  long steps() const override { return steps_before_ + current_steps(); }

  SimSample sample() const override {
    const double* y = N_VGetArrayPointer(y_);
    const Vector3d q(y[0], y[1], y[2]), qd(y[3], y[4], y[5]);
    SimSample out;
    out.t_s = t_;
    out.command_rad = frames_.held();
    out.base = setup_.base->at(t_);
    MechanismKinematics k = k_;  // the last right-hand side's state: the predictor's start
    PlatePose plate = warm_;
    if (!model_.evaluate(masses_, q, qd, &plate, &k, true)) return out;  // only after a failure
    model_.complete_elbows(&k);
    Vector3d tau;
    for (int i = 0; i < kNumLegs; ++i) {
      const ServoTorque st = servo_torque(model_.robot().servo, out.command_rad[i], q[i], qd[i]);
      tau[i] = st.torque_Nm;
      out.saturated[i] = st.saturated;
    }
    const Vector3d zero = Vector3d::Zero();
    const Vector3d qdd = model_.accelerations(k, out.base, tau, zero);
    out.config = k.config;
    out.servo_rate_radps = qd;
    out.servo_accel_radps2 = qdd;
    out.servo_torque_Nm = tau;
    out.plate = model_.plate_motion(k, out.base, qdd);
    out.joints = solve_reactions(JointGeometry::of(model_.kinematics(), k.config),
                                 model_.inertial_loads(k, out.base, qdd, zero))
                     .joints;
    return out;
  }

 private:
  static int rhs(double t, N_Vector yv, N_Vector ydotv, void* user) {
    auto* self = static_cast<FastSimulator*>(user);
    const double* y = N_VGetArrayPointer(yv);
    double* yd = N_VGetArrayPointer(ydotv);
    const Vector3d q(y[0], y[1], y[2]), qd(y[3], y[4], y[5]);
    MechanismKinematics& k = self->k_;
    if (!self->model_.evaluate(self->masses_, q, qd, &self->warm_, &k, true)) {
      k.valid = false;
      self->rhs_failed_ = true;
      self->rhs_error_ = fmt::format("servo angles [{:.3f}, {:.3f}, {:.3f}] rad have no plate pose", q[0], q[1], q[2]);
      self->warm_ = self->setup_.initial.plate;  // a fresh start for the retry at a smaller step
      return 1;  // recoverable: CVODE retries with a smaller step
    }
    self->rhs_failed_ = false;
    const BaseState base = self->setup_.base->at(t);
    const ServoSpec& servo = self->model_.robot().servo;
    Vector3d tau;
    for (int i = 0; i < kNumLegs; ++i) tau[i] = servo_torque(servo, self->frames_.held()[i], q[i], qd[i]).torque_Nm;
    const Vector3d qdd = self->model_.accelerations(k, base, tau, Vector3d::Zero());
    for (int i = 0; i < 3; ++i) {
      yd[i] = qd[i];
      yd[3 + i] = qdd[i];
    }
    return 0;
  }

  long current_steps() const {
    long n = 0;
    CVodeGetNumSteps(cvode_, &n);
    return n;
  }
  bool fail(std::string why) {
    error_ = std::move(why);
    return false;
  }
  void release() {
    if (cvode_) CVodeFree(&cvode_);
    if (ls_) SUNLinSolFree(ls_);
    if (A_) SUNMatDestroy(A_);
    if (y_) N_VDestroy(y_);
    if (abstol_) N_VDestroy(abstol_);
    if (ctx_) SUNContext_Free(&ctx_);
    cvode_ = nullptr, ls_ = nullptr, A_ = nullptr, y_ = nullptr, abstol_ = nullptr, ctx_ = nullptr;
  }

  const ReducedModel& model_;
  SimSetup setup_;
  MovingMasses masses_;
  ServoFrames frames_;
  mutable PlatePose warm_;  // the last plate pose: Newton's warm start
  MechanismKinematics k_;
  double t_ = 0.0;
  long steps_before_ = 0;
  std::string error_, rhs_error_;
  bool rhs_failed_ = false;
  SUNContext ctx_ = nullptr;
  void* cvode_ = nullptr;
  N_Vector y_ = nullptr, abstol_ = nullptr;
  SUNMatrix A_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
};
}  // namespace

std::unique_ptr<Simulator> make_fast_simulator(const ReducedModel& model, const SimSetup& setup) {
  return std::make_unique<FastSimulator>(model, setup);
}

}  // namespace stewie::dynamics
