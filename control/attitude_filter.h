#pragma once
// Attitude of one MPU6050 from its gyro and accelerometer: a nonlinear complementary filter on
// SO(3) (Mahony, Hamel and Pflimlin, IEEE TAC 2008) with gyro-bias estimation.
//
// The gyro is integrated; the accelerometer pulls the estimate toward "down" only while it
// measures gravity. Its trust weight w falls linearly from 1 at |a| = 1 g to 0 at
// |a| = 1 g +- accel_band_g, and is 0 beyond. Under boost the accelerometer reads thrust
// (|a| of 2..13 g, along the rocket axis), w = 0, and the filter runs on the gyro alone with
// the bias it learned on the pad; the bias estimate is frozen too. The attitude error through a
// boost is therefore (residual bias) x (boost time), e.g. 0.05 deg/s x 3 s = 0.15 deg, and the
// accelerometer re-levels the estimate after burnout at the rate set by kp.
// Yaw is not observable from gravity and is the gyro's integral.

#include "control/types.h"

namespace stewie::control {

struct AttitudeFilterConfig {
  float kp = 1.0f;             ///< accelerometer correction gain, rad/s per unit error
  float ki = 0.05f;            ///< bias learning gain, rad/s^2 per unit error
  float accel_band_g = 0.15f;  ///< |a| within 1 g +- band is trusted (linearly weighted)
  float max_bias_radps = 0.5f; ///< bias estimate limit (MPU6050 zero-rate offset <= 20 deg/s)
};

class AttitudeFilter {
 public:
  explicit AttitudeFilter(const AttitudeFilterConfig& config = {}) : config_(config) {}

  /// Starts from the tilt the accelerometer sees (yaw 0) and a gyro bias estimate (0 when the
  /// sensor was not at rest), clamped to max_bias_radps.
  void reset_from_accel(Vec3 accel_mps2, Vec3 gyro_bias_radps = {});

  /// One step: gyro in rad/s, specific force in m/s^2 (body frame), dt in s.
  void update(Vec3 gyro_radps, Vec3 accel_mps2, float dt_s);

  const Quat& attitude() const { return q_; }
  Euler euler() const;
  const Vec3& gyro_bias_radps() const { return bias_; }
  /// Weight given to the last accelerometer sample (0 under boost).
  float accel_weight() const { return accel_weight_; }

 private:
  AttitudeFilterConfig config_;
  Quat q_;
  Vec3 bias_;
  float accel_weight_ = 0.0f;
};

/// Z-Y-X angles of a unit quaternion.
Euler euler_from_quat(const Quat& q);
/// Attitude of frame b relative to frame a, given both relative to the same reference:
/// q_ab = conj(q_a) * q_b.
Quat relative(const Quat& q_a, const Quat& q_b);

}  // namespace stewie::control
