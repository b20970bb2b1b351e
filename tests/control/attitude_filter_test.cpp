// Attitude filter: a static tilt converges, bias is learned, a 12 g boost keeps the error
// bounded, and float integration over a flight matches a double-precision reference.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "control/attitude_filter.h"

namespace stewie::control {
namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr float kG = kStandardGravity_mps2;

Vec3 vf(const Eigen::Vector3d& v) { return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())}; }

// Angle between the filter's "up" and the true one: the tilt error, rad.
double tilt_error(const Quat& q, const Eigen::Quaterniond& truth) {
  const Eigen::Quaterniond e(q.w, q.x, q.y, q.z);
  const Eigen::Vector3d up_est = e.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_true = truth.conjugate() * Eigen::Vector3d::UnitZ();
  return std::acos(std::clamp(up_est.dot(up_true), -1.0, 1.0));
}

TEST(AttitudeFilter, StaticTiltConvergesAndTheBiasIsLearned) {
  AttitudeFilter f;
  f.reset_from_accel({0, 0, kG});  // starts level; the truth is 10 deg roll, -5 deg pitch
  const Eigen::Quaterniond truth = Eigen::AngleAxisd(-5 * kDeg, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(10 * kDeg, Eigen::Vector3d::UnitX());
  const Eigen::Vector3d up_body = truth.conjugate() * Eigen::Vector3d(0, 0, kG);
  const Vec3 bias{0.01f, -0.008f, 0.0f};  // rad/s (0.57 and 0.46 deg/s)
  for (int k = 0; k < 200 * 180; ++k) f.update(bias, vf(up_body), 0.005f);  // 180 s: the bias loop's slow pole is ki / kp = 0.05 1/s
  // Roll and pitch converge (yaw is unobservable, so compare tilt only), to within 0.05 deg.
  EXPECT_LT(tilt_error(f.attitude(), truth), 0.05 * kDeg);
  EXPECT_NEAR(f.euler().roll, 10 * kDeg, 0.05 * kDeg);
  EXPECT_NEAR(f.euler().pitch, -5 * kDeg, 0.05 * kDeg);
  // The tilt-axis bias components are learned (the one along "up" is not observable).
  EXPECT_NEAR(f.gyro_bias_radps().x, 0.01, 2e-3);
}

TEST(AttitudeFilter, TwelveGBoostKeepsTheErrorBounded) {
  // 60 s on the pad (learns the bias), then 3 s at 12 g along the body axis with a 30 deg/s
  // spin and 1 deg/s pitch rate. The accelerometer reads 13 g of thrust, not gravity.
  AttitudeFilter f;
  std::mt19937 rng(7);
  std::normal_distribution<double> gyro_noise(0.0, 0.05 * kDeg), accel_noise(0.0, 0.004 * 9.80665);
  const Eigen::Vector3d bias(0.5 * kDeg, -0.3 * kDeg, 0.2 * kDeg);
  Eigen::Quaterniond truth(Eigen::AngleAxisd(3 * kDeg, Eigen::Vector3d::UnitY()));
  const double dt = 0.005;
  auto accel = [&](const Eigen::Vector3d& f_world) {
    Eigen::Vector3d a = truth.conjugate() * f_world;
    for (int i = 0; i < 3; ++i) a[i] += accel_noise(rng);
    return vf(a);
  };
  auto gyro = [&](const Eigen::Vector3d& w) {
    Eigen::Vector3d g = w + bias;
    for (int i = 0; i < 3; ++i) g[i] += gyro_noise(rng);
    return vf(g);
  };
  f.reset_from_accel(accel(Eigen::Vector3d(0, 0, 9.80665)));
  for (int k = 0; k < 60 * 200; ++k) f.update(gyro(Eigen::Vector3d::Zero()), accel(Eigen::Vector3d(0, 0, 9.80665)), 0.005f);
  const double pad_error = tilt_error(f.attitude(), truth);
  EXPECT_LT(pad_error, 0.2 * kDeg);
  double worst = 0.0;
  const Eigen::Vector3d w(0, 1 * kDeg, 30 * kDeg);
  for (int k = 0; k < 3 * 200; ++k) {
    const Eigen::Vector3d axis = truth * Eigen::Vector3d::UnitZ();
    f.update(gyro(w), accel(12 * 9.80665 * axis + Eigen::Vector3d(0, 0, 9.80665)), 0.005f);
    EXPECT_EQ(f.accel_weight(), 0.0f);  // thrust is never mistaken for gravity
    truth = truth * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * dt, w.normalized()));
    worst = std::max(worst, tilt_error(f.attitude(), truth));
  }
  // Gyro-only through the boost: residual bias (< 0.05 deg/s after the pad) x 3 s, plus the
  // pad error and noise: 0.5 deg bounds it with margin.
  EXPECT_LT(worst, 0.5 * kDeg) << "pad error " << pad_error / kDeg << " deg";
  RecordProperty("boost_worst_tilt_error_deg", std::to_string(worst / kDeg));
}

TEST(AttitudeFilter, FloatIntegrationOverAFlightMatchesDouble) {
  // 300 s at 200 Hz of a tumbling body (gyro only, no corrections): the float filter against
  // an exact double-precision reference. Float round-off accumulates as a random walk,
  // ~sqrt(60000) * 6e-8 = 1.5e-5 rad; 1e-3 rad (0.06 deg) bounds it with a wide margin.
  AttitudeFilterConfig cfg;
  cfg.kp = 0;
  cfg.ki = 0;
  AttitudeFilter f(cfg);
  f.reset_from_accel({0, 0, kG});
  Eigen::Quaterniond ref = Eigen::Quaterniond::Identity();
  double worst = 0.0;
  for (int k = 0; k < 300 * 200; ++k) {
    const double t = k * 0.005;
    const Eigen::Vector3d w(0.3 * std::sin(0.7 * t), 0.2 * std::cos(0.3 * t), 0.5);
    f.update(vf(w), {0, 0, 0}, 0.005f);
    ref = ref * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * 0.005, w.normalized()));
    ref.normalize();
    const Eigen::Quaterniond e(f.attitude().w, f.attitude().x, f.attitude().y, f.attitude().z);
    worst = std::max(worst, e.angularDistance(ref));
  }
  // The filter's first-order step adds a truncation error of |w|^3 dt^2 / 24 per second-ish;
  // at 0.6 rad/s this is ~2e-7 rad/s, i.e. ~6e-5 rad over 300 s: also inside the bound.
  EXPECT_LT(worst, 1e-3);
  RecordProperty("float_vs_double_rad", std::to_string(worst));
}

}  // namespace
}  // namespace stewie::control
