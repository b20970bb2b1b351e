#pragma once
// Joint reactions of the 3-RRS from the loads on its bodies: an exact kernel on Eigen.
//
// Given where every body is and the net load on each (weights, and in dynamics the d'Alembert
// inertia loads), the nine ball-force components follow from nine linear equations: for each
// rod, the moment about its elbow axis (a pin carries none), which fixes one component of its
// ball force directly, and the plate's six equilibrium equations for the other six. Every other
// reaction then follows body by body, down each leg to the servo, whose torque is the servo
// joint's moment about its axis. This is the same statics Simbody solves
// (tests hold the two together to 1e-9), at a fraction of the cost: about 1 us.

#include <array>

#include "dynamics/kinematics.h"

namespace stewie::dynamics {

/// The reaction at one joint: what the parent body exerts on the child, at the joint point,
/// in the base frame. Names come from the id (robot.h): joint_name(id) etc.
struct JointReaction {
  int id = 0;
  Eigen::Vector3d p_BJ_B = Eigen::Vector3d::Zero();       ///< joint point
  Eigen::Vector3d axis_B = Eigen::Vector3d::Zero();       ///< revolute axis (zero for a ball)
  Eigen::Vector3d force_B_N = Eigen::Vector3d::Zero();    ///< on the child, by the parent
  Eigen::Vector3d moment_B_Nm = Eigen::Vector3d::Zero();  ///< about p_BJ_B, on the child

  const std::string& name() const { return joint_name(id); }
  const char* kind() const { return joint_kind(id); }
  const std::string& parent() const { return joint_parent_name(id); }
  const std::string& child() const { return joint_child_name(id); }
};
using JointReactions = std::array<JointReaction, kNumJoints>;

/// A load on one body: a force and a moment about the point p_B, in the base frame.
struct BodyLoad {
  Eigen::Vector3d p_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_B_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d moment_B_Nm = Eigen::Vector3d::Zero();

  /// Adds a force acting at `point_B` (its moment about p_B comes with it).
  void add_force_at(const Eigen::Vector3d& force_N, const Eigen::Vector3d& point_B) {
    force_B_N += force_N;
    moment_B_Nm += (point_B - p_B).cross(force_N);
  }
};

struct MechanismLoads {
  BodyLoad plate;  ///< the plate with its payload
  std::array<BodyLoad, kNumLegs> crank;
  std::array<BodyLoad, kNumLegs> rod;
};

/// Where the joints of one configuration are, in B: what the kernel needs of the geometry.
struct JointGeometry {
  std::array<Eigen::Vector3d, kNumLegs> p_S, p_E, p_ball, axis;
  static JointGeometry of(const Kinematics& kin, const Configuration& config);
};

struct ReactionSolution {
  JointReactions joints;
  Eigen::Vector3d servo_torque_Nm = Eigen::Vector3d::Zero();  ///< on the crank, about its axis
};

/// Solves the reactions that hold every body against `loads`. The geometry must not be
/// singular (check Kinematics::locked_conditioning first): a singular pose gives non-finite
/// numbers, which the caller must treat as "no answer".
ReactionSolution solve_reactions(const JointGeometry& geometry, const MechanismLoads& loads);

/// Mass properties of the moving bodies, each in its own frame (C, R, P), computed once per
/// robot and payload.
struct MovingMasses {
  geometry::MassProperties crank;  ///< the crank alone (the rotor is not part of it)
  /// The servo rotor's reflected inertia (N^2 J_motor), kg m^2: armature on each servo
  /// coordinate, about the servo axis only, on the motor side of the output shaft. Its inertia
  /// torque J alpha is carried by the motor, not by the gear train's output shaft.
  double rotor_inertia_kgm2 = 0.0;
  geometry::MassProperties rod;
  geometry::MassProperties plate;              ///< the plate alone
  geometry::MassProperties plate_and_payload;  ///< the plate with the payload fixed to it
  Payload payload;
  static MovingMasses of(const Robot& robot, const Payload& payload);
};

/// The quasi-static loads of the rigid robot at rest: every body's apparent weight m g_app at
/// its centre of mass (the payload's at its own) and an extra force at the plate point.
MechanismLoads static_loads(const MovingMasses& masses, const BodyPoses& poses,
                            const Eigen::Vector3d& gravity_B_mps2, const Eigen::Vector3d& plate_force_B_N);

}  // namespace stewie::dynamics
