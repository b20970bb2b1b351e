#pragma once
// MuJoCo on stewie's MJCF export (dynamics/mjcf_export.h), shared by the cross-check test and
// the benchmarks: load the export, put it in a stewie configuration, solve its rigid statics
// from MuJoCo's own constraint Jacobian, step it. MuJoCo's headers stay in tests/ (this file,
// its .cpp, tests/dynamics/mujoco_crosscheck_test.cpp, tests/benchmarks/mujoco_bench.cpp).

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>

#include "dynamics/kinematics.h"
#include "dynamics/mjcf_export.h"

namespace stewie::testing {

/// MuJoCo's rigid statics at one configuration: the multipliers of the three connects (the
/// force on each rod tip, in B) and the servo actuators' forces, from
///   qfrc_bias - qfrc_passive - qfrc_applied = J_eq' lambda + moment' tau   (qvel = 0, 12 x 12).
struct MujocoStatics {
  Eigen::Vector3d servo_torque_Nm = Eigen::Vector3d::Zero();  ///< actuator force, on the crank about axis_B
  std::array<Eigen::Vector3d, dynamics::kNumLegs> ball_force_on_rod_B_N;  ///< lambda of legN.ball
  double residual = 0.0;         ///< |A x - b| / |b| of the solve
  double connect_error_m = 0.0;  ///< largest |efc_pos| of the connect rows: loop closure of the pose
  int equality_rows = 0;         ///< 9 when the three connects are active
};

/// A robot exported to MJCF and loaded in MuJoCo, with its own mjData. Not thread-safe.
class MujocoRobot {
 public:
  /// Writes the MJCF (and meshes) into `dir` (created) and loads it with mj_loadXML. Throws
  /// std::runtime_error with MuJoCo's message when it does not load.
  MujocoRobot(const dynamics::Robot& robot, const dynamics::MjcfOptions& options, const std::string& dir);
  ~MujocoRobot();
  MujocoRobot(const MujocoRobot&) = delete;
  MujocoRobot& operator=(const MujocoRobot&) = delete;

  mjModel* model() const { return m_; }
  mjData* data() const { return d_; }
  const std::string& xml_path() const { return xml_path_; }
  const dynamics::Kinematics& kinematics() const { return kin_; }

  /// qpos for a stewie configuration (elbows relative to their home angles), qvel = 0. With
  /// `reset` (for a new run) everything else is reset too (mj_resetData: time 0, warm starts,
  /// controls); without, only qpos and qvel change (the statics need no more).
  void set_configuration(const dynamics::Configuration& config, bool reset = true);
  /// Servo angles and the plate pose now (from qpos and the plate body's frame).
  Eigen::Vector3d servo_rad() const;
  dynamics::PlatePose plate_pose() const;

  /// The rigid statics at the configuration set (every servo held, everything at rest) under an
  /// apparent gravity and a force at the plate reference point. Runs mj_forward with a dense
  /// constraint Jacobian (or, with `full_forward` false, only mj_fwdPosition and mj_fwdVelocity:
  /// the Jacobian and the bias, without MuJoCo's own constraint solve, which the statics do not
  /// use); the 12 x 12 solve is a column-pivoting QR.
  MujocoStatics solve_rigid_statics(const Eigen::Vector3d& gravity_B_mps2, const Eigen::Vector3d& plate_force_B_N,
                                    bool full_forward = true);

  int servo_qpos(int leg) const { return servo_qpos_[leg]; }
  int servo_dof(int leg) const { return servo_dof_[leg]; }
  int plate_body() const { return plate_body_; }
  int actuator(int leg) const { return actuator_[leg]; }

 private:
  dynamics::Kinematics kin_;
  dynamics::Configuration home_;
  std::string xml_path_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  std::array<int, dynamics::kNumLegs> servo_qpos_{}, servo_dof_{}, elbow_qpos_{}, actuator_{}, connect_{};
  int plate_qpos_ = 0, plate_body_ = 0;
};

}  // namespace stewie::testing
