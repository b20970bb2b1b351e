#include "control/flight_controller.h"

#include "control/fmath.h"

namespace stewie::control {
namespace {
bool finite3(Vec3 v) { return fmath::is_finite(v.x) && fmath::is_finite(v.y) && fmath::is_finite(v.z); }
bool within(Vec3 v, float r) { return fmath::abs(v.x) <= r && fmath::abs(v.y) <= r && fmath::abs(v.z) <= r; }
}  // namespace

FlightController::FlightController(const ControllerConfig& config) : config_(config) {
  for (int i = 0; i < 2; ++i) filter_[i] = AttitudeFilter(config.filter);
  for (int j = 0; j < kNumLegs; ++j) pid_[j] = Pid(config.pid[j]);
}

void FlightController::reset(const ImuSample& top, const ImuSample& base, uint32_t now_us) {
  filter_[kTop].reset_from_accel(top.accel_mps2);
  filter_[kBase].reset_from_accel(base.accel_mps2);
  last_good_us_[kTop] = last_good_us_[kBase] = now_us;
  last_sample_us_[kTop] = top.timestamp_us;
  last_sample_us_[kBase] = base.timestamp_us;
  last_step_us_ = now_us;
  last_ = ControlOutput{};
  last_.plate = filter_[kTop].euler();
  last_.base = filter_[kBase].euler();
  last_.plate_in_base = euler_from_quat(relative(filter_[kBase].attitude(), filter_[kTop].attitude()));
  ball_heights_B(config_.reference == LevelReference::kGravity ? last_.plate : last_.plate_in_base,
                 config_.geometry, last_.ball_z_m);
  last_.setpoint_z_m = median3(last_.ball_z_m[0], last_.ball_z_m[1], last_.ball_z_m[2]);
  for (int j = 0; j < kNumLegs; ++j) {
    // Start each PID from neutral at the measured height, so the derivative sees no step.
    restart_pid(j, 0.0f, last_);
    last_.pulse[j] = angle_to_pulse(0.0f, config_.servo[j]);
  }
  holding_ = false;
}

void FlightController::restart_pid(int leg, float output, const ControlOutput& at) {
  const float e = at.setpoint_z_m - at.ball_z_m[leg];
  if (config_.error_mode == ErrorMode::kSigned) pid_[leg].reset(output, at.ball_z_m[leg], e);
  else pid_[leg].reset(output, -fmath::abs(e), fmath::abs(e));
}

uint32_t FlightController::ingest(Imu which, const ImuSample& s, uint32_t now_us, bool* accepted) {
  *accepted = false;
  const uint32_t stale = which == kTop ? kTopImuStale : kBaseImuStale;
  const uint32_t nan = which == kTop ? kTopImuNan : kBaseImuNan;
  const uint32_t range = which == kTop ? kTopImuRange : kBaseImuRange;
  uint32_t status = 0;
  if (s.fresh) {
    if (!finite3(s.gyro_radps) || !finite3(s.accel_mps2)) {
      status |= nan;
      ++faults_.imu_nan[which];
    } else if (!within(s.gyro_radps, config_.gyro_range_radps) || !within(s.accel_mps2, config_.accel_range_mps2)) {
      // A reading at full scale is clipped: the true value is unknown.
      status |= range;
      ++faults_.imu_range[which];
    } else {
      const float dt = static_cast<float>(s.timestamp_us - last_sample_us_[which]) * 1e-6f;
      // Integrate over the real interval since the last used sample, bounded so one late
      // sample after a dropout cannot fling the estimate.
      filter_[which].update(s.gyro_radps, s.accel_mps2, fmath::clamp(dt, 0.0f, 4.0f * config_.period_s));
      last_sample_us_[which] = s.timestamp_us;
      last_good_us_[which] = now_us;
      *accepted = true;
    }
  }
  if (now_us - last_good_us_[which] > config_.stale_timeout_us) {
    status |= stale;
    ++faults_.imu_stale[which];
  }
  return status;
}

ControlOutput FlightController::step(const ImuSample& top, const ImuSample& base, uint32_t now_us) {
  ++faults_.steps;
  ControlOutput out = last_;
  out.status = kStatusOk;
  // A step that starts more than half a period late missed its deadline.
  const uint32_t period_us = static_cast<uint32_t>(config_.period_s * 1e6f + 0.5f);
  const uint32_t elapsed_us = now_us - last_step_us_;
  if (elapsed_us > period_us + period_us / 2) {
    out.status |= kDeadlineMissed;
    ++faults_.deadline_missed;
  }
  const float dt = fmath::clamp(static_cast<float>(elapsed_us) * 1e-6f, 0.25f * config_.period_s, 4.0f * config_.period_s);
  last_step_us_ = now_us;

  bool top_accepted = false, base_accepted = false;
  out.status |= ingest(kTop, top, now_us, &top_accepted);
  out.status |= ingest(kBase, base, now_us, &base_accepted);
  out.plate = filter_[kTop].euler();
  out.base = filter_[kBase].euler();
  out.plate_in_base = euler_from_quat(relative(filter_[kBase].attitude(), filter_[kTop].attitude()));
  const Euler& level = config_.reference == LevelReference::kGravity ? out.plate : out.plate_in_base;

  if (out.status & kTopImuStale) {
    // No trustworthy plate attitude: hold, then after safe_after slew to neutral.
    holding_ = true;
    if (now_us - last_good_us_[kTop] > config_.safe_after_us) {
      out.status |= kSafeMode;
      ++faults_.safe_steps;
      const float step_rad = config_.safe_slew_radps * dt;
      for (int j = 0; j < kNumLegs; ++j) {
        out.servo_angle_rad[j] -= fmath::clamp(out.servo_angle_rad[j], -step_rad, step_rad);
      }
    } else {
      out.status |= kHoldingOutput;
      ++faults_.held_steps;
    }
  } else if (!top_accepted) {
    // No new plate measurement this step (not fresh, or rejected): no new control action.
    out.status |= kHoldingOutput;
    ++faults_.held_steps;
    holding_ = true;
  } else {
    ball_heights_B(level, config_.geometry, out.ball_z_m);
    out.setpoint_z_m = median3(out.ball_z_m[0], out.ball_z_m[1], out.ball_z_m[2]);
    for (int j = 0; j < kNumLegs; ++j) {
      const float e = out.setpoint_z_m - out.ball_z_m[j];
      if (holding_) restart_pid(j, out.servo_angle_rad[j], out);  // resume bumplessly
      if (config_.error_mode == ErrorMode::kSigned) {
        out.servo_angle_rad[j] = pid_[j].update(e, out.ball_z_m[j], dt);
      } else {
        // The paper's form: E = |Z_o - Z_p| and D = Kd dE/dt (measurement = -E).
        const float E = fmath::abs(e);
        out.servo_angle_rad[j] = pid_[j].update(E, -E, dt);
      }
    }
    holding_ = false;
  }
  bool saturated = false;
  for (int j = 0; j < kNumLegs; ++j) {
    out.pulse[j] = angle_to_pulse(out.servo_angle_rad[j], config_.servo[j]);
    saturated = saturated || out.pulse[j].saturated || pid_[j].limits().output_saturated;
  }
  if (saturated) {
    out.status |= kOutputSaturated;
    ++faults_.output_saturated;
  }
  last_ = out;
  return out;
}

}  // namespace stewie::control
