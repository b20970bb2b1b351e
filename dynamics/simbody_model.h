#pragma once
// The Simbody multibody model of the 3-RRS: the reference for every fast path. This header is
// Simbody-free; the model lives behind a pointer so that only simbody_model.cpp compiles
// Simbody's headers.
//
// Tree: Ground -Ball-> base (its rotation prescribed at the acceleration level),
//       base -Pin-> crank_i -Pin-> rod_i (i = 1..3), base -Free-> plate -Weld-> payload;
// each loop is closed by a Constraint::Ball between rod_i's tip and the plate. The model works
// in a frame that falls with gravity and moves with the base origin, so uniform gravity and
// the base's acceleration act together as the apparent force -m f on every body (a force
// element; base_motion.h). A servo is either locked (a Motion holds its angle: statics, where
// the servo torque is the motion's multiplier) or driven (the servo force element of
// servo_model.h acts on its pin). Simbody fixes mass properties when the system is built, so
// the model keeps one system per payload, built on first use (about a millisecond).

#include <memory>
#include <string>
#include <vector>

#include "dynamics/simulator.h"

namespace stewie::dynamics {

/// Quasi-static load: the apparent gravity on every body, the payload and one force at the
/// plate point.
struct StaticLoad {
  Eigen::Vector3d gravity_B_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d plate_force_B_N = Eigen::Vector3d::Zero();  ///< at the plate reference point
  Payload payload;
};

struct StaticSolution {
  JointReactions joints;  ///< leg1.servo, leg1.elbow, leg1.ball, leg2.servo, ...
  Eigen::Vector3d servo_torque_Nm = Eigen::Vector3d::Zero();  ///< on the crank, about axis_B
  /// Spatial reaction across the plate's Free mobilizer [moment; force]: zero up to round-off
  /// when the loops carry every load (a built-in check).
  Eigen::Matrix<double, 6, 1> plate_free_reaction = Eigen::Matrix<double, 6, 1>::Zero();
  double constraint_error_m = 0.0;  ///< largest loop-closure error of the configuration
};

/// Forward dynamics at one instant with the servos driven.
struct DynamicSolution {
  Eigen::Vector3d servo_accel_radps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d servo_torque_Nm = Eigen::Vector3d::Zero();  ///< what the servo law applied
  Eigen::Vector3d gear_torque_Nm = Eigen::Vector3d::Zero();   ///< the output shaft's: servo_torque - J_rotor servo_accel
  JointReactions joints;
  Eigen::Vector3d a_BP_B = Eigen::Vector3d::Zero();      ///< plate origin, relative to B
  Eigen::Vector3d alpha_BP_B = Eigen::Vector3d::Zero();  ///< plate, relative to B
};

struct Topology {
  int links = 0;                 ///< bodies including the base (Gruebler's N)
  int revolute_joints = 0;
  int ball_joints = 0;
  int mobilities = 0;            ///< generalized speeds of the mechanism (base excluded)
  int constraint_equations = 0;  ///< rows of the constraint Jacobian G
  int constraint_rank = 0;       ///< numerical rank of G
  int dof = 0;                   ///< mobilities - rank(G), at the home pose
  int gruebler_dof = 0;          ///< 6 (N - 1 - J) + sum of joint freedoms
};

class SimbodyModel {
 public:
  /// Builds the Simbody system (without payload) once. Throws std::runtime_error if Simbody
  /// rejects it.
  explicit SimbodyModel(const Robot& robot);
  ~SimbodyModel();
  SimbodyModel(const SimbodyModel&) = delete;
  SimbodyModel& operator=(const SimbodyModel&) = delete;

  const Robot& robot() const;
  const Kinematics& kinematics() const;
  /// Topology and mobility, the rank computed from Simbody's G at the home pose.
  const Topology& topology() const { return topology_; }

  /// Servos locked at config.servo_rad, everything at rest, under `load`: realizes
  /// Acceleration and returns every joint reaction and the servo torques. Thread-safe (own
  /// State). Cost: about one constrained-acceleration solve (tens of microseconds).
  StaticSolution solve_static(const Configuration& config, const StaticLoad& load) const;

  /// Servos driven by their position loops holding `command_rad`, the servos turning at
  /// `servo_rate_radps` (every other speed follows from the constraints, solved with Simbody's
  /// own constraint Jacobian), the base in state `base`: Simbody's accelerations and reactions.
  /// The independent answer the fast plant is checked against.
  DynamicSolution solve_dynamics(const Configuration& config, const Eigen::Vector3d& servo_rate_radps,
                                 const Eigen::Vector3d& command_rad, const BaseState& base, const Payload& payload,
                                 const Eigen::Vector3d& plate_force_B_N) const;

  /// Kinetic energy at a configuration and servo rates (speeds as in solve_dynamics), J.
  double kinetic_energy_J(const Configuration& config, const Eigen::Vector3d& servo_rate_radps,
                          const Payload& payload) const;

  /// A simulator of this model with its own state and integrator.
  std::unique_ptr<Simulator> simulator(const SimSetup& setup) const;

  /// Simbody's own Assembler, from `guess` with the servos locked at `servo_rad`: an
  /// independent forward kinematics used by tests. Returns the assembled plate pose.
  PlatePose assemble_with_simbody(const Eigen::Vector3d& servo_rad, const Configuration& guess) const;

  struct System;  ///< one Simbody system (per payload; rigid or flexible): simbody_system.h
  /// The system for a payload, built on first use. `flexible`: the linearisation's system, with
  /// the robot's Structure and the servos' small-signal law (simbody_system.h).
  const System& system_for(const Payload& payload, bool flexible = false) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Topology topology_;
};

}  // namespace stewie::dynamics
