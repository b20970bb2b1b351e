#pragma once
// The Simbody multibody model of the 3-RRS. This header is Simbody-free: the model lives
// behind a pointer so that only model.cpp compiles Simbody's headers.
//
// Tree: Ground -Pin-> crank_i -Pin-> rod_i (i = 1..3), Ground -Free-> plate; each loop is
// closed by a Constraint::Ball between rod_i's tip and the plate. The servos are held by
// Motion::Steady(0) on the crank pins, so the servo torque is a motion multiplier.

#include <memory>
#include <string>
#include <vector>

#include "dynamics/kinematics.h"

namespace stewie::dynamics {

/// The reaction at one joint: what the parent body exerts on the child, at the joint point.
struct JointReaction {
  std::string name;    ///< "leg1.servo", "leg1.elbow", "leg1.ball", ...
  std::string kind;    ///< "revolute" or "ball"
  std::string parent;  ///< "base", "leg1.crank", "leg1.rod"
  std::string child;   ///< "leg1.crank", "leg1.rod", "plate"
  Eigen::Vector3d p_BJ_B = Eigen::Vector3d::Zero();     ///< joint point
  Eigen::Vector3d axis_B = Eigen::Vector3d::Zero();     ///< revolute axis (zero for a ball)
  Eigen::Vector3d force_B_N = Eigen::Vector3d::Zero();  ///< on the child, by the parent
  Eigen::Vector3d moment_B_Nm = Eigen::Vector3d::Zero();  ///< about p_BJ_B, on the child
};

/// Quasi-static load: the apparent gravity on every body and one force at the plate point.
struct StaticLoad {
  Eigen::Vector3d gravity_B_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d plate_force_B_N = Eigen::Vector3d::Zero();  ///< at the plate reference point
};

struct StaticSolution {
  std::vector<JointReaction> joints;  ///< leg1.servo, leg1.elbow, leg1.ball, leg2.servo, ...
  Eigen::Vector3d servo_torque_Nm = Eigen::Vector3d::Zero();  ///< on the crank, about axis_B
  /// Spatial reaction across the plate's Free mobilizer [moment; force]: zero up to round-off
  /// when the loops carry every load (a built-in check).
  Eigen::Matrix<double, 6, 1> plate_free_reaction = Eigen::Matrix<double, 6, 1>::Zero();
  double constraint_error_m = 0.0;  ///< largest loop-closure error of the configuration
};

struct Topology {
  int links = 0;                 ///< bodies including the base (Gruebler's N)
  int revolute_joints = 0;
  int ball_joints = 0;
  int mobilities = 0;            ///< generalized speeds in the Simbody tree
  int constraint_equations = 0;  ///< rows of the constraint Jacobian G
  int constraint_rank = 0;       ///< numerical rank of G
  int dof = 0;                   ///< mobilities - rank(G), at the home pose
  int gruebler_dof = 0;          ///< 6 (N - 1 - J) + sum of joint freedoms
};

class Model {
 public:
  /// Builds the Simbody system once. Throws std::runtime_error if Simbody rejects it.
  explicit Model(const Robot& robot);
  ~Model();
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  const Robot& robot() const;
  const Kinematics& kinematics() const;
  /// Topology and mobility, the rank computed from Simbody's G at the home pose.
  const Topology& topology() const { return topology_; }

  /// Servos held at config.servo_rad, everything at rest, under `load`: realizes Acceleration
  /// and returns every joint reaction and the servo torques. Thread-safe (own State).
  /// Cost: about one constrained-acceleration solve (tens of microseconds).
  StaticSolution solve_static(const Configuration& config, const StaticLoad& load) const;

  /// Simbody's own Assembler, from `guess` with the servos locked at `servo_rad`: an
  /// independent forward kinematics used by tests. Returns the assembled plate pose.
  PlatePose assemble_with_simbody(const Eigen::Vector3d& servo_rad, const Configuration& guess) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Topology topology_;
};

}  // namespace stewie::dynamics
