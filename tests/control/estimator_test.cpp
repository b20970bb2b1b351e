// The paper's estimator: known attitudes give the ball heights of its Z_p formula.
#include <gtest/gtest.h>

#include <cmath>

#include "control/estimator.h"
#include "firmware/app/robot_params.h"

namespace stewie::control {
namespace {

// STEWIE's geometry, as the firmware has it (generated from the robot file).
EstimatorGeometry geometry() {
  namespace rp = firmware::robot_params;
  EstimatorGeometry g;
  for (int i = 0; i < 3; ++i) g.ball_T[i] = {rp::kBallInPlate_m[i][0], rp::kBallInPlate_m[i][1], rp::kBallInPlate_m[i][2]};
  g.z_BT_m = rp::kPlateHomeHeight_m;
  return g;
}

// The paper's Z_p, typed from its equation, in double.
double paper_zp(double tX, double tY, const Vec3& p, double zBT) {
  return -std::sin(tY) * p.x + std::cos(tY) * std::sin(tX) * p.y + std::cos(tY) * std::cos(tX) * p.z + zBT;
}

TEST(Estimator, LevelPlateGivesEqualHeights) {
  float z[3];
  ball_heights_B(Euler{}, geometry(), z);
  for (float zi : z) EXPECT_FLOAT_EQ(zi, 0.072f - 0.008f);
}

TEST(Estimator, KnownAttitudesMatchThePaperFormula) {
  const auto g = geometry();
  // By hand, 10 deg roll: leg1 (y = 37 mm) rises by 37 sin(10 deg) = 6.425 mm, with z scaled by cos.
  float z[3];
  ball_heights_B(Euler{0.1745329f, 0.0f, 0.0f}, g, z);
  EXPECT_NEAR(z[0], 0.037 * std::sin(0.1745329) - 0.008 * std::cos(0.1745329) + 0.072, 1e-7);
  for (const Euler& e : {Euler{0.05f, -0.08f, 0.3f}, Euler{-0.2f, 0.15f, -1.0f}, Euler{0.0f, 0.2f, 2.0f}}) {
    ball_heights_B(e, g, z);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(z[i], paper_zp(e.roll, e.pitch, g.ball_T[i], g.z_BT_m), 2e-8) << i;
  }
  // Z_p does not depend on yaw (the paper's formula has no theta_Z).
  float za[3], zb[3];
  ball_heights_B(Euler{0.1f, 0.1f, 0.0f}, g, za);
  ball_heights_B(Euler{0.1f, 0.1f, 1.3f}, g, zb);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(za[i], zb[i], 1e-8);
}

TEST(Estimator, FullPositionIsARigidMotion) {
  // Distances between ball centres are preserved by B_T_T * T_T_P.
  const auto g = geometry();
  Vec3 p[3];
  ball_positions_B(Euler{0.3f, -0.2f, 0.7f}, g, p);
  const Vec3 d0 = g.ball_T[0] - g.ball_T[1], d1 = p[0] - p[1];
  EXPECT_NEAR(std::sqrt(dot(d0, d0)), std::sqrt(dot(d1, d1)), 1e-8);
}

TEST(Estimator, MedianOfEveryOrder) {
  const float v[3] = {1.0f, 2.0f, 3.0f};
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& p : perms) EXPECT_EQ(median3(v[p[0]], v[p[1]], v[p[2]]), 2.0f);
  EXPECT_EQ(median3(1.0f, 1.0f, 5.0f), 1.0f);
}

}  // namespace
}  // namespace stewie::control
