#pragma once
// Quasi-static load cases: the servos hold a pose while an apparent gravity (a load factor),
// a payload and a plate force act. Produces every joint reaction and the margins.

#include <limits>
#include <string>
#include <vector>

#include "dynamics/model.h"

namespace stewie::loads {

/// Where the plate is held: by a tilt and heave (solved by inverse kinematics), or by servo
/// angles (forward kinematics).
struct PoseSpec {
  enum class Kind { kTiltHeave, kServoAngles } kind = Kind::kTiltHeave;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double heave_m = 0.0;  ///< from the home pose, along base z
  Eigen::Vector3d servo_rad = Eigen::Vector3d::Zero();
};

struct QuasiStaticCase {
  std::string name;
  Eigen::Vector3d gravity_B_mps2 = Eigen::Vector3d::Zero();  ///< apparent gravity, base frame
  double payload_kg = 0.0;                                   ///< point mass at the plate point
  Eigen::Vector3d plate_force_B_N = Eigen::Vector3d::Zero();  ///< at the plate point
  PoseSpec pose;
  double factor_of_safety = 1.5;
};

struct ServoMargin {
  std::string name;
  double torque_Nm = 0.0;        ///< torque the servo applies to its crank, about its axis
  double stall_torque_Nm = 0.0;
  double margin = 0.0;
};

struct Capacity {
  double allowable_N = 0.0;
  double applied_N = 0.0;  ///< magnitude of the resultant force the legs exert on the plate
  double margin = 0.0;
};

/// Independent checks computed for every case (not inputs to the verdict).
struct CaseChecks {
  double equilibrium_residual = 0.0;  ///< |sum servo reactions + loads| / |loads|
  double plate_free_reaction_N = 0.0;  ///< force across the plate's Free mobilizer (should be 0)
  double constraint_error_m = 0.0;
  double locked_conditioning = 0.0;  ///< 0 = singular pose
};

struct CaseResult {
  QuasiStaticCase input;
  bool ok = false;    ///< false: the case could not be evaluated, see error
  std::string error;
  dynamics::Configuration config;
  Eigen::Vector3d plate_rpy_rad = Eigen::Vector3d::Zero();
  std::vector<dynamics::JointReaction> joints;
  std::vector<ServoMargin> servos;
  Capacity capacity;
  CaseChecks checks;
  bool pass = false;  ///< ok and every margin >= 0
};

/// NASA-STD-5001 style margin of safety: allowable / (fos * applied) - 1. Infinite when
/// nothing is applied.
inline double margin_of_safety(double allowable, double fos, double applied) {
  if (applied <= 0.0) return std::numeric_limits<double>::infinity();
  return allowable / (fos * applied) - 1.0;
}

/// Pose for a case, by inverse or forward kinematics, or the reason it has none.
dynamics::KinematicsResult resolve_pose(const dynamics::Kinematics& kin, const PoseSpec& pose);

/// Evaluates one case. Never throws for a case's own problems (unreachable, singular): those
/// come back as ok = false with the reason, naming the case.
CaseResult evaluate(const dynamics::Model& model, const QuasiStaticCase& c);

}  // namespace stewie::loads
