#pragma once
// The plant linearised about a loaded equilibrium: what modal, sine and random vibration
// analyses need (loads/vibration/vibration.h). Built from the Simbody model with the robot's structural
// compliance (links as beams, joints as bushings, Structure in robot.h), or from the rigid
// mechanism when the structure is rigid. Simbody gives the mass matrix M and the constraint
// Jacobian G; the stiffness K (with the geometric stiffness of the preload) and the damping C
// are the derivatives of Simbody's generalised forces at the equilibrium; everything is
// projected onto the constraint manifold (an orthonormal null-space basis of G). This header is
// Simbody-free.
//
//   M x'' + C x' + K x = -Gamma a        a: base accelerations [ax, ay, az, alpha_x, alpha_y,
//                                           alpha_z] (m/s^2, rad/s^2), base frame
//   y = y0 + Yx x + Yv x' + Yb a          y: the outputs below

#include <Eigen/Core>
#include <string>
#include <vector>

#include "dynamics/plant.h"

namespace stewie::dynamics {

/// The outputs of a linear model, in order.
namespace linear_output {
inline constexpr int kPlateAccel = 0;   ///< 3: the plate's specific force at its origin, B (an accelerometer on it)
inline constexpr int kServoTorque = 3;  ///< 3: each servo motor's torque (the servo law's), N m
/// 3: each output shaft's torque, the gear train's on the crank: the motor's less the rotor's
/// inertia torque J_rotor servo_accel, N m
inline constexpr int kGearTorque = 6;
inline constexpr int kJointForce = 9;   ///< 9 x 3: each joint's force (parent on child), B
inline constexpr int kCount = 9 + 3 * kNumJoints;
}  // namespace linear_output

/// A moving body's small motion per unit of the reduced coordinates: rows 0-2 its rotation
/// vector, rows 3-5 the displacement of its origin (B).
struct BodyMotion {
  std::string name;  ///< "plate", "leg1.crank", "leg1.rod", ...
  Eigen::Vector3d p_BO_B = Eigen::Vector3d::Zero();  ///< its origin at the equilibrium
  Eigen::MatrixXd map;                               ///< 6 x n
};

struct LinearModel {
  bool ok = false;
  std::string error;                 ///< when !ok: why (no equilibrium, singular pose)
  Configuration equilibrium;         ///< the loaded pose
  int n = 0;                         ///< degrees of freedom (after the constraints)
  int full_dof = 0;                  ///< mobilities before the constraints
  bool structural = false;           ///< built with compliant links or joints
  Eigen::MatrixXd M, K, K_structure, C;  ///< n x n; K_structure: the compliant members' part of K
  double structural_damping_ratio = 0.0;  ///< hysteretic damping of K_structure
  Eigen::MatrixXd Gamma;             ///< n x 6
  Eigen::VectorXd y0;                ///< static outputs
  Eigen::MatrixXd Yx, Yv, Yb;        ///< kCount x n, kCount x n, kCount x 6
  std::vector<BodyMotion> bodies;
  double equilibrium_residual_N = 0.0;  ///< largest generalised force left at the equilibrium
};

/// Linearises the plant with the servos commanded to `command_rad` (a pose's angles), under the
/// apparent gravity and payload: the compliant equilibrium (servo deflection, and with
/// compliant structure every member's deflection and preload) first, then the matrices.
/// Returns ok = false with the reason when there is no equilibrium to linearise about.
/// Cost: a few hundred Simbody evaluations (tens of milliseconds).
LinearModel linearize(const Plant& plant, const Eigen::Vector3d& command_rad, const Eigen::Vector3d& gravity_B_mps2,
                      const Payload& payload);

}  // namespace stewie::dynamics
