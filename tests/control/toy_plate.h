#pragma once
// A quasi-static test plant for the flight controller: three servos with a 20 ms first-order
// lag raise their ball centres by r sin(theta) over a fixed misalignment of the base; the plate
// is the plane through the three ball centres, and its IMU reads gravity in the plate frame
// and the plate's rate. (The full closed-loop dynamics are the simulator's job; this is a
// known-answer plant: level means the three heights agree.)

#include <algorithm>
#include <array>
#include <cmath>

#include "control/estimator.h"

namespace stewie::testing {

class ToyPlate {
 public:
  ToyPlate(const control::EstimatorGeometry& g, std::array<double, 3> misalignment_m) : g_(g), d_(misalignment_m) {
    last_ = attitude();
  }

  /// The servos move toward their commands with a 20 ms lag.
  void servo_step(const float command_rad[3], double dt) {
    for (int j = 0; j < 3; ++j) theta_[j] += (command_rad[j] - theta_[j]) * (dt / 0.02);
  }
  double height_m(int j) const { return d_[j] + 0.015 * std::sin(theta_[j]); }
  double spread_m() const {
    const double a = height_m(0), b = height_m(1), c = height_m(2);
    return std::max({a, b, c}) - std::min({a, b, c});
  }
  /// Plate roll and pitch (R = Ry(pitch) Rx(roll)) from the plane through the ball centres.
  std::array<double, 2> attitude() const {
    double p[3][3];
    for (int j = 0; j < 3; ++j) {
      p[j][0] = g_.ball_T[j].x;
      p[j][1] = g_.ball_T[j].y;
      p[j][2] = height_m(j);
    }
    const double a[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
    const double b[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
    double n[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    const double nn = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) * (n[2] < 0 ? -1 : 1);
    // R e_z = n with R = Ry(pitch) Rx(roll): n = (cos r sin p, -sin r, cos r cos p).
    return {-std::asin(n[1] / nn), std::atan2(n[0], n[2])};
  }
  /// Specific force at rest in the plate frame: R^T (0, 0, g).
  control::Vec3 accel_mps2() const {
    const auto e = attitude();
    const double g = control::kStandardGravity_mps2;
    return {static_cast<float>(-std::sin(e[1]) * g), static_cast<float>(std::cos(e[1]) * std::sin(e[0]) * g),
            static_cast<float>(std::cos(e[1]) * std::cos(e[0]) * g)};
  }
  /// Plate rate since the last call (small angles: Euler rates).
  control::Vec3 gyro_radps(double dt) {
    const auto e = attitude();
    const control::Vec3 w{static_cast<float>((e[0] - last_[0]) / dt), static_cast<float>((e[1] - last_[1]) / dt), 0.0f};
    last_ = e;
    return w;
  }

 private:
  control::EstimatorGeometry g_;
  std::array<double, 3> d_;
  double theta_[3] = {0, 0, 0};
  std::array<double, 2> last_;
};

}  // namespace stewie::testing
