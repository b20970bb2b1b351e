#include "control/attitude_filter.h"

#include "control/fmath.h"

namespace stewie::control {
namespace {
Quat multiply(const Quat& a, const Quat& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
Quat normalized(const Quat& q) {
  const float n = fmath::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}
// "Up" (the reference z axis) expressed in the body frame: R^T e_z.
Vec3 up_in_body(const Quat& q) {
  return {2.0f * (q.x * q.z - q.w * q.y), 2.0f * (q.y * q.z + q.w * q.x),
          q.w * q.w - q.x * q.x - q.y * q.y + q.z * q.z};
}
}  // namespace

Euler euler_from_quat(const Quat& q) {
  Euler e;
  e.roll = fmath::atan2(2.0f * (q.w * q.x + q.y * q.z), 1.0f - 2.0f * (q.x * q.x + q.y * q.y));
  e.pitch = fmath::asin(2.0f * (q.w * q.y - q.z * q.x));
  e.yaw = fmath::atan2(2.0f * (q.w * q.z + q.x * q.y), 1.0f - 2.0f * (q.y * q.y + q.z * q.z));
  return e;
}

Quat relative(const Quat& q_a, const Quat& q_b) {
  return multiply(Quat{q_a.w, -q_a.x, -q_a.y, -q_a.z}, q_b);
}

void AttitudeFilter::reset_from_accel(Vec3 a, Vec3 bias) {
  // At rest the accelerometer measures the reaction to gravity: "up" in the body frame.
  const float roll = fmath::atan2(a.y, a.z);
  const float pitch = fmath::atan2(-a.x, fmath::sqrt(a.y * a.y + a.z * a.z));
  const float cr = fmath::cos(0.5f * roll), sr = fmath::sin(0.5f * roll);
  const float cp = fmath::cos(0.5f * pitch), sp = fmath::sin(0.5f * pitch);
  q_ = {cr * cp, sr * cp, cr * sp, -sr * sp};
  const float b = config_.max_bias_radps;
  bias_ = {fmath::clamp(bias.x, -b, b), fmath::clamp(bias.y, -b, b), fmath::clamp(bias.z, -b, b)};
}

Euler AttitudeFilter::euler() const { return euler_from_quat(q_); }

void AttitudeFilter::update(Vec3 gyro, Vec3 accel, float dt) {
  const float a_norm = fmath::sqrt(dot(accel, accel));
  const float dev_g = fmath::abs(a_norm / kStandardGravity_mps2 - 1.0f);
  accel_weight_ = dev_g >= config_.accel_band_g ? 0.0f : 1.0f - dev_g / config_.accel_band_g;

  Vec3 correction{};
  if (accel_weight_ > 0.0f) {
    // Error: rotation that takes the estimated up direction onto the measured one.
    const Vec3 measured_up = (1.0f / a_norm) * accel;
    const Vec3 e = cross(measured_up, up_in_body(q_));
    correction = (config_.kp * accel_weight_) * e;
    bias_ = bias_ - (config_.ki * accel_weight_ * dt) * e;
    const float b = config_.max_bias_radps;
    bias_ = {fmath::clamp(bias_.x, -b, b), fmath::clamp(bias_.y, -b, b), fmath::clamp(bias_.z, -b, b)};
  }
  const Vec3 w = gyro - bias_ + correction;
  // q_dot = 0.5 q (0, w); first-order step then renormalise.
  const Quat dq = multiply(q_, Quat{0.0f, w.x, w.y, w.z});
  const float h = 0.5f * dt;
  q_ = normalized(Quat{q_.w + h * dq.w, q_.x + h * dq.x, q_.y + h * dq.y, q_.z + h * dq.z});
}

}  // namespace stewie::control
