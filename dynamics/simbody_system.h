#pragma once
// Internal to dynamics/ (it includes Simbody): the Simbody system behind SimbodyModel, shared
// by simbody_model.cpp (statics, dynamics, the Simbody plant) and simbody_linearize.cpp.
//
// Two kinds of system, both built on demand per payload:
//   rigid     Pin servo and elbow joints, Constraint::Ball ball joints: the mechanism of the
//             plants and the statics.
//   flexible  the robot's Structure (robot.h): a servo or elbow joint with a compliant member
//             becomes a Bushing mobilizer (6 mobilities, with its first rotation the joint's own
//             axis) whose other coordinates carry the series stiffness of the members there, or
//             are held by Constraint::ConstantCoordinate where every member is rigid; a compliant
//             ball socket becomes a spring between the rod tip and the plate.

#include <Simbody.h>

#include <vector>

#include "dynamics/servo_model.h"
#include "dynamics/simbody_model.h"

namespace stewie::dynamics {
namespace simbody {

inline SimTK::Vec3 to_simtk(const Eigen::Vector3d& v) { return SimTK::Vec3(v.x(), v.y(), v.z()); }
inline Eigen::Vector3d to_eigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }
inline SimTK::Mat33 to_simtk(const Eigen::Matrix3d& m) {
  SimTK::Mat33 out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = m(i, j);
  return out;
}
inline Eigen::Matrix3d to_eigen(const SimTK::Rotation& R) {
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = R[i][j];
  return out;
}

// Where the per-state inputs live: discrete variables of the force subsystem, allocated when
// the system's topology is realized.
struct StateSlots {
  mutable SimTK::DiscreteVariableIndex base_motion;  // const BaseMotion*, Instance stage
  mutable SimTK::DiscreteVariableIndex command;      // Vec3 servo commands, Dynamics stage
  mutable SimTK::DiscreteVariableIndex servo_state;  // std::array<ServoState, 3>, Dynamics stage
};

}  // namespace simbody

struct SimbodyModel::System {
  const Robot& robot;
  /// For linearisation: the robot's Structure (compliant links and joints as above), Euler
  /// angles for every rotation (so q and u line up), and the servos' small-signal law (their
  /// gain without the dead band: a vibration's amplitude exceeds it). No locked state.
  const bool flexible;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::Force::DiscreteForces discrete{forces, matter};
  SimTK::MobilizedBody::Ball base;
  SimTK::MobilizedBody crank[kNumLegs];  // Pin, or Bushing (q0: the servo angle)
  // The servo rotors (when the rotor inertia is not zero): a flywheel of the reflected inertia
  // on a Pin from Ground, its angle coupled to the servo angle (crank q0). Turning about its
  // axis alone and driven by the servo angle relative to the base, it is armature on the servo
  // coordinate (as MuJoCo's), on the motor side of the output shaft's springs.
  SimTK::MobilizedBody rotor[kNumLegs];
  bool has_rotor = false;
  SimTK::MobilizedBody rod[kNumLegs];    // Pin, or Bushing (q0: the elbow angle)
  SimTK::MobilizedBody::Free plate;
  SimTK::MobilizedBody::Weld payload;  // only when the payload has mass
  bool has_payload = false;
  SimTK::Motion::Steady lock[kNumLegs];  // rigid system: a locked servo holds its angle
  SimTK::Constraint::Ball ball[kNumLegs];
  bool ball_constraint = true;  // false: ball springs (flexible joints)
  double k_ball_along_rod = 0.0, k_ball_across = 0.0;
  SimTK::Force::Custom field, servo, ball_springs;
  std::vector<SimTK::Force> structural;  // every compliant member's force element
  simbody::StateSlots slots;
  std::vector<SimTK::MobilizedBody> moving;  // every body that feels the apparent force
  SimTK::State locked_state, driven_state;   // realized to Model: copied for every evaluation

  System(const Robot& robot, const Payload& payload, bool flexible);
  /// The servo law this system applies.
  ServoSpec servo_spec;

  // A state at a configuration (base frame = ground orientation), locked or driven, with the
  // base motion set and realized to Instance. Compliant members start undeformed.
  SimTK::State state_at(const Configuration& c, bool driven, const BaseMotion* motion) const;
  // Servo rates -> every speed, from Simbody's constraint Jacobian; the base turns at w.
  void set_speeds(SimTK::State& s, const Eigen::Vector3d& servo_rate, const Eigen::Vector3d& w_base_B) const;
  // Joint reactions at Acceleration stage, in the base frame.
  JointReactions reactions(const SimTK::State& s) const;
  Configuration configuration(const SimTK::State& s) const;
  void set_command(SimTK::State& s, const Eigen::Vector3d& command) const;
  void set_servo_states(SimTK::State& s, const std::array<ServoState, kNumLegs>& states) const;
  // The ball spring's force on the plate (rod on plate), in Ground. Position stage.
  SimTK::Vec3 ball_spring_force(const SimTK::State& s, int leg) const;
};

}  // namespace stewie::dynamics
