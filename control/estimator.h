#pragma once
// The paper's robot-state estimator: the top plate's attitude, through forward kinematics,
// gives the ball-joint positions in the base frame.
//   B_T_P = B_T_T * T_T_P,  B_T_T = [R_zyx(theta_Z, theta_Y, theta_X), (0, 0, B_Z_T)]
//   Z_p = -sin(tY) x + cos(tY) sin(tX) y + cos(tY) cos(tX) z + B_Z_T
// (The paper prints the product as T_T_P * B_T_T; the composition that gives its own Z_p is
// B_T_T * T_T_P, which is what is implemented.)

#include "control/types.h"

namespace stewie::control {

/// Geometry the estimator needs, passed in by the caller (never hard-coded here).
struct EstimatorGeometry {
  Vec3 ball_T[kNumLegs];  ///< ball centres in the top-plate frame T, m
  float z_BT_m = 0.0f;    ///< B_Z_T: fixed offset of the plate frame above the base frame, m
};

/// Rotation matrix of Z-Y-X angles, row-major.
struct Mat3 {
  float m[3][3];
};
Mat3 rotation_zyx(const Euler& e);

/// Ball-joint positions in the base frame: B_T_T * T_T_P for each leg.
void ball_positions_B(const Euler& attitude, const EstimatorGeometry& g, Vec3 out[kNumLegs]);

/// The paper's Z_p for each leg (the z row of the same product).
void ball_heights_B(const Euler& attitude, const EstimatorGeometry& g, float z_out[kNumLegs]);

/// Median of three values: the paper's set-point Z_o.
float median3(float a, float b, float c);

}  // namespace stewie::control
