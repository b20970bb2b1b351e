#pragma once
// Closed-form and Newton kinematics of the 3-RRS, independent of Simbody. Used to assemble the
// Simbody model exactly, and as the independent answer its reactions are checked against.

#include <string>
#include <vector>

#include "dynamics/robot.h"

namespace stewie::dynamics {

/// Pose of the plate frame P in the base frame B.
struct PlatePose {
  Eigen::Vector3d p_BP_B = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_BP = Eigen::Matrix3d::Identity();
};

/// R = Rz(yaw) * Ry(pitch) * Rx(roll): the paper's Z-Y-X convention.
Eigen::Matrix3d rotation_from_rpy(double roll_rad, double pitch_rad, double yaw_rad);
/// Inverse of rotation_from_rpy, as [roll, pitch, yaw]; pitch in [-pi/2, pi/2].
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R);

/// Every coordinate of an assembled mechanism.
struct Configuration {
  Eigen::Vector3d servo_rad = Eigen::Vector3d::Zero();  ///< crank angle from its zero direction
  Eigen::Vector3d elbow_rad = Eigen::Vector3d::Zero();  ///< rod angle from the crank, about the axis
  PlatePose plate;
};

/// The robot's bodies: the base, the plate, and a crank and a rod per leg.
enum class BodyKind { kBase, kPlate, kCrank, kRod };

/// Where every moving body is: crank frames C, rod frames R, plate frame P, in B.
struct BodyPoses {
  Eigen::Isometry3d X_BC[kNumLegs];
  Eigen::Isometry3d X_BR[kNumLegs];
  Eigen::Isometry3d X_BP;
  /// The pose of one body (identity for the base; `leg` is used for cranks and rods).
  Eigen::Isometry3d of(BodyKind body, int leg) const {
    switch (body) {
      case BodyKind::kPlate: return X_BP;
      case BodyKind::kCrank: return X_BC[leg];
      case BodyKind::kRod: return X_BR[leg];
      default: return Eigen::Isometry3d::Identity();
    }
  }
};

/// One part of the robot where a configuration puts it: every part of every body, with the
/// leg bodies once per leg. `name` is "base.servo1", "plate.top_plate", "leg2.rod.link2".
struct PlacedPart {
  std::string name;
  BodyKind body;
  int leg;                      ///< -1 for the base and the plate
  const geometry::Body* owner;  ///< the body description, in the Robot
  const geometry::Part* part;   ///< points into the Robot
  Eigen::Isometry3d X_BS;       ///< the part's shape frame in B
};
/// Every part placed at `poses` (base first, then plate, then per leg crank and rod parts).
std::vector<PlacedPart> place_parts(const Robot& robot, const BodyPoses& poses);

/// A kinematics answer: either a configuration or the reason there is none.
struct KinematicsResult {
  bool ok = false;
  std::string error;
  Configuration config;
};

class Kinematics {
 public:
  /// Precomputes the home pose (all servos at 0). Throws std::runtime_error when the robot
  /// cannot be assembled at home.
  explicit Kinematics(const Robot& robot);

  /// The plate pose with every servo at 0; heave is measured from here.
  const PlatePose& home() const { return home_.plate; }

  /// Servo angles for a plate tilt and heave. The plate's x, y and yaw are parasitic (set by
  /// the mechanism) and are solved for. Fails with a reason when a leg cannot reach or a servo
  /// would go beyond its travel. Cost: a 3x3 Newton solve plus three closed-form legs.
  KinematicsResult inverse(double roll_rad, double pitch_rad, double heave_m) const;

  /// Plate pose for servo angles: a 6x6 Newton solve started from home. Fails with a reason
  /// when a servo angle is beyond travel or Newton does not converge.
  KinematicsResult forward(const Eigen::Vector3d& servo_rad) const;

  /// The plate pose for servo angles by Newton from `*plate` (a warm start: the pose of a
  /// nearby configuration), in place; no travel check. Returns false when Newton does not
  /// converge. Cost: about 1 us per iteration; from a close start, one or two iterations.
  bool solve_plate(const Eigen::Vector3d& servo_rad, PlatePose* plate) const;

  /// The whole configuration (elbow angles added) of servo angles and a plate pose that closes
  /// the loops with them.
  Configuration complete(const Eigen::Vector3d& servo_rad, const PlatePose& plate) const;

  /// Crank tip (elbow axis point) of a leg, in B.
  Eigen::Vector3d elbow_point_B(int leg, double servo_rad) const;
  /// Ball centre of a leg for a plate pose, in B.
  Eigen::Vector3d ball_point_B(int leg, const PlatePose& plate) const;

  /// sigma_min / sigma_max of the 6x6 closure Jacobian with the servos locked (rotations scaled
  /// by the ball radius). Near 0 the plate can move with the servos held: a singular pose
  /// where static reactions are unbounded.
  double locked_conditioning(const Configuration& config) const;

  /// Poses of every body frame for an assembled configuration (frames as in robot.h).
  BodyPoses body_poses(const Configuration& config) const;

  /// Empty when every angle is within the servo's travel, else a message naming the leg.
  std::string check_travel(const Eigen::Vector3d& servo_rad) const;

  const Robot& robot() const { return robot_; }

 private:
  Eigen::Vector3d leg_plane_normal(int leg) const { return robot_.legs[leg].axis_B; }
  Eigen::Vector3d crank_up_B(int leg) const;  // axis x crank_zero: direction of +angle at 0
  double elbow_angle(int leg, double servo_rad, const Eigen::Vector3d& ball_B) const;

  Robot robot_;
  Configuration home_;
  double branch_sign_[kNumLegs] = {-1.0, -1.0, -1.0};
};

}  // namespace stewie::dynamics
