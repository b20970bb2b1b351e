#include "control/pid.h"

#include "control/fmath.h"

namespace stewie::control {

float Pid::update(float error, float measurement, float dt) {
  limits_ = {};
  if (!(dt > 0.0f) || !fmath::is_finite(dt) || !fmath::is_finite(error) || !fmath::is_finite(measurement)) {
    limits_.rejected = true;
    return output_;
  }
  // Derivative of the measurement, low-passed: alpha = dt / (dt + 1 / (2 pi fc)).
  if (primed_) {
    const float raw = -(measurement - last_measurement_) / dt;
    const float tau = 1.0f / (2.0f * kPi * gains_.derivative_cutoff_hz);
    const float alpha = dt / (dt + tau);
    derivative_ += alpha * (raw - derivative_);
  }
  last_measurement_ = measurement;
  primed_ = true;

  const float p = gains_.kp * error;
  const float d = gains_.kd * derivative_;
  // Conditional integration: integrate unless the unclamped output is already beyond a limit
  // and the error would push it further.
  const float trial = p + integrator_ + gains_.ki * error * dt + d;
  const bool pushing_high = trial > gains_.out_max && error > 0.0f;
  const bool pushing_low = trial < gains_.out_min && error < 0.0f;
  const float integrator_before = integrator_;
  if (!pushing_high && !pushing_low) integrator_ += gains_.ki * error * dt;
  // The integrator alone may never hold the output beyond its range; when it reaches an end,
  // the loop has run out of authority, and that is a saturation too.
  if (pushing_high || pushing_low || integrator_ > gains_.out_max || integrator_ < gains_.out_min) {
    limits_.output_saturated = true;
  }
  integrator_ = fmath::clamp(integrator_, gains_.out_min, gains_.out_max);

  float u = p + integrator_ + d;
  if (u > gains_.out_max || u < gains_.out_min) {
    limits_.output_saturated = true;
    u = fmath::clamp(u, gains_.out_min, gains_.out_max);
  }
  if (gains_.rate_limit_per_s > 0.0f) {
    const float step = gains_.rate_limit_per_s * dt;
    if (u > output_ + step || u < output_ - step) {
      limits_.rate_limited = true;
      // Held back in the direction the error drives: no integration this step.
      if ((u > output_ + step && error > 0.0f) || (u < output_ - step && error < 0.0f)) integrator_ = integrator_before;
      u = fmath::clamp(u, output_ - step, output_ + step);
    }
  }
  output_ = u;
  return u;
}

void Pid::shift(float delta) {
  if (!fmath::is_finite(delta)) return;
  output_ = fmath::clamp(output_ + delta, gains_.out_min, gains_.out_max);
  integrator_ = fmath::clamp(integrator_ + delta, gains_.out_min, gains_.out_max);
}

void Pid::reset(float output, float measurement, float error) {
  output_ = fmath::clamp(output, gains_.out_min, gains_.out_max);
  integrator_ = fmath::clamp(output_ - gains_.kp * error, gains_.out_min, gains_.out_max);
  derivative_ = 0.0f;
  last_measurement_ = measurement;
  primed_ = true;
  limits_ = {};
}

}  // namespace stewie::control
