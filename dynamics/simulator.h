#pragma once
// A simulator steps one plant's state through time: the servos driven by their position loops
// (servo_model.h), the base moving as prescribed (base_motion.h), the payload a rigid body on
// the plate. Two implementations share this interface and the servo law:
//   simbody  the closed-loop Simbody model with a servo force element, on Simbody's own
//            Runge-Kutta-Merson integrator (the reference);
//   fast     the reduced model in the three servo angles (reduced_model.h) on SUNDIALS CVODE
//            (BDF, for the stiff servo loop).
// A simulator is one case's (or one thread's) state; the models behind it are built once per
// robot (plant.h).
//
// The servo reads its command once per PWM frame (servo.frame_hz): set_command() takes effect
// at the next frame boundary, at or after the current time, and is held until the one after.

#include <memory>
#include <string>

#include "dynamics/base_motion.h"
#include "dynamics/reduced_model.h"
#include "dynamics/servo_model.h"

namespace stewie::dynamics {

enum class PlantKind { kSimbody, kFast };
const char* plant_name(PlantKind kind);

struct SimSetup {
  Payload payload;
  std::shared_ptr<const BaseMotion> base;        ///< required
  Configuration initial;                         ///< assembled; at rest unless initial_rate is set
  Eigen::Vector3d initial_rate_radps = Eigen::Vector3d::Zero();  ///< servo rates at t0
  Eigen::Vector3d initial_command_rad = Eigen::Vector3d::Zero();  ///< held from t0
  double t0_s = 0.0;
  /// Integrator accuracy: relative, and absolute in rad (rates: this / 1 ms). The defaults
  /// keep the two plants within 1e-6 rad of each other on the reference transients (tests).
  double relative_tolerance = 1e-7;
  double angle_tolerance_rad = 1e-9;
};

/// Everything a report or a sensor model needs at one instant. Vectors in B.
struct SimSample {
  double t_s = 0.0;
  Configuration config;
  Eigen::Vector3d servo_rate_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d servo_accel_radps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d command_rad = Eigen::Vector3d::Zero();  ///< the commands the servos hold now
  Eigen::Vector3d servo_torque_Nm = Eigen::Vector3d::Zero();  ///< the motor's (the servo law's), on the servo coordinate
  /// The torque the output shaft carries from the gear train into the crank: the motor's less
  /// the rotor's inertia torque, servo_torque - J_rotor servo_accel (equal at rest).
  Eigen::Vector3d gear_torque_Nm = Eigen::Vector3d::Zero();
  std::array<bool, kNumLegs> saturated = {false, false, false};
  PlateMotion plate;
  BaseState base;
  JointReactions joints;

  /// What an accelerometer fixed to the plate at p_PQ_P reads, in the plate frame: its
  /// absolute acceleration less gravity (the base's specific force plus every relative and
  /// rotating-frame term).
  Eigen::Vector3d specific_force_P(const Eigen::Vector3d& p_PQ_P) const;
  /// What a gyro on the plate reads, in the plate frame (absolute angular velocity).
  Eigen::Vector3d angular_velocity_P() const;
};

class Simulator {
 public:
  virtual ~Simulator() = default;
  /// The command the servos take at their next frame boundary, rad.
  virtual void set_command(const Eigen::Vector3d& command_rad) = 0;
  /// Integrates to t_s. Returns false when the plant cannot go on (the mechanism left its
  /// workspace, or the integrator failed); error() says why and the state stays at the last
  /// good time.
  virtual bool advance_to(double t_s) = 0;
  virtual double time_s() const = 0;
  /// The outputs at the current time (computes reactions: a few microseconds). Without
  /// `reactions`, `joints` and the elbow angles are left empty (the fast plant may take the
  /// accelerations from its integrator's interpolant): what the sensors need, for less.
  virtual SimSample sample(bool reactions = true) const = 0;
  /// A servo fault from now on: limp, jammed where it is now, or normal again. The change is a
  /// discontinuity; the integrator restarts at it.
  virtual void set_servo_condition(int leg, ServoCondition condition) = 0;
  virtual ServoState servo_state(int leg) const = 0;
  virtual const std::string& error() const = 0;
  /// Integrator steps taken so far (for benchmarks).
  virtual long steps() const = 0;
};

/// The servo's sample-and-hold, shared by both simulators: frame k starts at k / frame_hz.
class ServoFrames {
 public:
  ServoFrames(double frame_hz, double t0_s, const Eigen::Vector3d& command_rad);
  void set_pending(const Eigen::Vector3d& command_rad) { pending_ = command_rad; }
  /// The next frame boundary strictly after t (or at t, when it has not been latched yet).
  double next_boundary_s() const { return next_k_ / hz_; }
  /// Latches the pending command at the boundary; returns true when the held one changed.
  bool latch();
  const Eigen::Vector3d& held() const { return held_; }

 private:
  double hz_;
  long next_k_;
  Eigen::Vector3d pending_, held_;
};

}  // namespace stewie::dynamics
