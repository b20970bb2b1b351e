// PID: closed-form step response of a first-order plant, anti-windup, limits, bumpless reset.
#include <gtest/gtest.h>

#include <cmath>

#include "control/pid.h"

namespace stewie::control {
namespace {

PidGains wide(float kp, float ki, float kd) {
  PidGains g;
  g.kp = kp;
  g.ki = ki;
  g.kd = kd;
  g.out_min = -1e6f;
  g.out_max = 1e6f;
  return g;
}

TEST(Pid, ProportionalLoopOnAFirstOrderPlantMatchesItsClosedForm) {
  // Plant dy/dt = (K u - y) / tau, discretised exactly (zero-order hold): y+ = a y + (1-a) K u.
  // With u = kp (r - y): y[k] = y_ss (1 - lambda^k), lambda = a - (1-a) K kp,
  // y_ss = r K kp / (1 + K kp). Continuous time: y(t) = y_ss (1 - exp(-(1 + K kp) t / tau)).
  const double K = 2.0, tau = 0.2, kp = 1.5, r = 1.0, dt = 0.001;
  Pid pid(wide(static_cast<float>(kp), 0, 0));
  const double a = std::exp(-dt / tau), lambda = a - (1 - a) * K * kp, y_ss = r * K * kp / (1 + K * kp);
  double y = 0.0;
  for (int k = 1; k <= 1000; ++k) {
    const float u = pid.update(static_cast<float>(r - y), static_cast<float>(y), static_cast<float>(dt));
    y = a * y + (1 - a) * K * u;
    // Float arithmetic of the controller: 1e-6 relative.
    EXPECT_NEAR(y, y_ss * (1 - std::pow(lambda, k)), 2e-6) << k;
    // Discretisation: the ZOH loop differs from continuous time by O(dt / tau) = 0.5 %.
    EXPECT_NEAR(y, y_ss * (1 - std::exp(-(1 + K * kp) * k * dt / tau)), 0.006 * y_ss) << k;
  }
}

TEST(Pid, IntegralActionRemovesTheSteadyStateError) {
  const double K = 2.0, tau = 0.2, dt = 0.001;
  Pid pid(wide(1.5f, 5.0f, 0));
  const double a = std::exp(-dt / tau);
  double y = 0.0;
  for (int k = 0; k < 10000; ++k) y = a * y + (1 - a) * K * pid.update(static_cast<float>(1.0 - y), static_cast<float>(y), 0.001f);
  EXPECT_NEAR(y, 1.0, 1e-5);
}

TEST(Pid, AntiWindupLeavesSaturationAtOnce) {
  PidGains g = wide(1.0f, 50.0f, 0);
  g.out_min = -1.0f;
  g.out_max = 1.0f;
  Pid pid(g);
  for (int k = 0; k < 2000; ++k) pid.update(10.0f, 0.0f, 0.005f);  // 10 s pushing high
  EXPECT_TRUE(pid.limits().output_saturated);
  EXPECT_LE(pid.integrator(), 1.0f);
  // Reverse the error: without anti-windup an integrator of 10 s * 50 * 10 = 5000 would hold
  // the output at +1 for 10 s; here it leaves saturation within 0.1 s.
  int steps = 0;
  while (pid.update(-0.5f, 0.0f, 0.005f) >= 1.0f && steps < 2000) ++steps;
  EXPECT_LT(steps, 20);
}

TEST(Pid, DerivativeActsOnTheMeasurementOnly) {
  Pid pid(wide(0, 0, 1.0f));
  pid.update(0.0f, 0.0f, 0.005f);
  EXPECT_EQ(pid.update(5.0f, 0.0f, 0.005f), 0.0f);  // a set-point step: no kick
  EXPECT_LT(pid.update(5.0f, 0.01f, 0.005f), 0.0f);  // measurement rising: damping pushes down
}

TEST(Pid, RateLimitIsObeyedAndReported) {
  PidGains g = wide(100.0f, 0, 0);
  g.rate_limit_per_s = 2.0f;
  Pid pid(g);
  const float u = pid.update(1.0f, 0.0f, 0.01f);
  EXPECT_FLOAT_EQ(u, 0.02f);
  EXPECT_TRUE(pid.limits().rate_limited);
}

TEST(Pid, BumplessResetContinuesFromTheGivenOutput) {
  Pid pid(wide(3.0f, 10.0f, 0.5f));
  for (int k = 0; k < 50; ++k) pid.update(0.3f, 0.1f * k, 0.005f);
  pid.reset(0.25f, 4.0f);
  EXPECT_FLOAT_EQ(pid.update(0.0f, 4.0f, 0.005f), 0.25f);
  // With an error present at the switch the proportional part is absorbed by the integrator:
  // the output moves by one step of integration only (ki e dt = 10 * 0.2 * 0.005 = 0.01).
  pid.reset(0.25f, 4.0f, 0.2f);
  EXPECT_NEAR(pid.update(0.2f, 4.0f, 0.005f), 0.26f, 1e-6f);
}

TEST(Pid, NonPositiveOrNonFiniteDtChangesNothing) {
  Pid pid(wide(2.0f, 5.0f, 0.1f));
  for (int k = 0; k < 10; ++k) pid.update(0.1f, 0.01f * k, 0.005f);
  const float u = pid.output(), i = pid.integrator();
  for (float dt : {0.0f, -0.005f, std::nanf(""), INFINITY}) {
    EXPECT_EQ(pid.update(0.1f, 0.2f, dt), u);
    EXPECT_TRUE(pid.limits().rejected);
    EXPECT_EQ(pid.integrator(), i);
  }
  EXPECT_EQ(pid.update(std::nanf(""), 0.2f, 0.005f), u);  // a NaN error is rejected too
  EXPECT_TRUE(pid.limits().rejected);
  EXPECT_FALSE((pid.update(0.1f, 0.1f, 0.005f), pid.limits().rejected));
}

TEST(Pid, IntegratorDoesNotWindUpWhileTheRateLimitHoldsTheOutputBack) {
  // kp = 1, ki = 10 against a 0.1 /s rate limit: for 1 s at e = 1 the output can only ramp to
  // 0.1. Integrating anyway would leave I = ki e t = 10, and the output would then overshoot
  // for 100 s at the rate limit. With the fix the integrator stays at what the output reached.
  PidGains g = wide(1.0f, 10.0f, 0);
  g.rate_limit_per_s = 0.1f;
  Pid pid(g);
  for (int k = 0; k < 100; ++k) pid.update(1.0f, 0.0f, 0.01f);
  EXPECT_NEAR(pid.output(), 0.1f, 1e-5f);
  EXPECT_LE(pid.integrator(), pid.output());
  // Error gone: the output comes back toward zero at once instead of climbing further.
  const float before = pid.output();
  pid.update(0.0f, 0.0f, 0.01f);
  EXPECT_LE(pid.output(), before);
}

TEST(Pid, ShiftMovesOutputAndIntegratorTogether) {
  Pid pid(wide(0, 1.0f, 0));
  pid.update(0.5f, 0, 0.1f);  // I = 0.05
  pid.shift(0.02f);
  EXPECT_FLOAT_EQ(pid.integrator(), 0.07f);
  EXPECT_FLOAT_EQ(pid.output(), 0.07f);
  EXPECT_FLOAT_EQ(pid.update(0.0f, 0, 0.1f), 0.07f);  // and the next update continues from there
}

}  // namespace
}  // namespace stewie::control
