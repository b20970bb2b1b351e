#pragma once
// PID as shipped on flight hardware: gains per instance, derivative on the measurement through
// a first-order low-pass, integral anti-windup, output and rate limits, bumpless reset.
//
//   u = kp e + I + D,   I += ki e dt (only while the output is not pushing into a limit),
//   D = -kd d(measurement)/dt, low-passed with cutoff derivative_cutoff_hz,
//   then u is clamped to [out_min, out_max] and its change per second to rate_limit.
// "Pushing into a limit" covers both limits: the output's range and its rate. While the rate
// limiter holds the output back in the direction the error drives it, the integrator does not
// grow (it would otherwise wind up during every large move and overshoot after it).
// An update with dt <= 0, or with a non-finite input, changes nothing and returns the last
// output (limits().rejected says so).

#include "control/types.h"

namespace stewie::control {

struct PidGains {
  float kp = 0.0f;
  float ki = 0.0f;
  float kd = 0.0f;
  float derivative_cutoff_hz = 20.0f;
  float out_min = -1.0f;
  float out_max = 1.0f;
  float rate_limit_per_s = 0.0f;  ///< 0 = no rate limit
};

/// What the last update had to limit. Reported, never silent.
struct PidLimits {
  bool output_saturated = false;
  bool rate_limited = false;
  bool rejected = false;  ///< dt <= 0 or a non-finite input: the update changed nothing
};

class Pid {
 public:
  explicit Pid(const PidGains& gains = {}) : gains_(gains) {}

  void set_gains(const PidGains& gains) { gains_ = gains; }
  const PidGains& gains() const { return gains_; }

  /// One step. `error` drives P and I; `measurement` drives D (derivative on measurement, so a
  /// set-point step gives no derivative kick). dt in seconds, > 0.
  float update(float error, float measurement, float dt_s);

  /// Bumpless reset: loads the integrator so that an update with this `error` at this
  /// `measurement` returns `output` (plus one step of integration): the output does not jump
  /// when control resumes. The derivative filter restarts from zero.
  void reset(float output, float measurement, float error = 0.0f);

  /// Moves the output and the integrator by `delta` (clamped to the output range), so the next
  /// updates continue from the shifted output: the controller's heave centring uses it.
  void shift(float delta);

  float output() const { return output_; }
  float integrator() const { return integrator_; }
  const PidLimits& limits() const { return limits_; }

 private:
  PidGains gains_;
  float integrator_ = 0.0f;
  float derivative_ = 0.0f;
  float last_measurement_ = 0.0f;
  float output_ = 0.0f;
  bool primed_ = false;
  PidLimits limits_;
};

}  // namespace stewie::control
