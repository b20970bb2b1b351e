#include "control/flight_controller.h"

#include "control/fmath.h"

namespace stewie::control {
namespace {
bool finite3(Vec3 v) { return fmath::is_finite(v.x) && fmath::is_finite(v.y) && fmath::is_finite(v.z); }
float min2(float a, float b) { return a < b ? a : b; }
float max2(float a, float b) { return a > b ? a : b; }
bool within(Vec3 v, float r) { return fmath::abs(v.x) <= r && fmath::abs(v.y) <= r && fmath::abs(v.z) <= r; }
}  // namespace

FlightController::FlightController(const ControllerConfig& config) : config_(config) {
  for (int i = 0; i < 2; ++i) filter_[i] = AttitudeFilter(config.filter);
  for (int j = 0; j < kNumLegs; ++j) pid_[j] = Pid(config.pid[j]);
}

void FlightController::reset(const ImuSample& top, const ImuSample& base, uint32_t now_us) {
  ++faults_.resets;
  last_sample_us_[kTop] = top.timestamp_us;
  last_sample_us_[kBase] = base.timestamp_us;
  last_good_us_[kTop] = last_good_us_[kBase] = now_us;
  last_step_us_ = now_us;
  last_ = ControlOutput{};
  for (int j = 0; j < kNumLegs; ++j) {
    pid_[j] = Pid(config_.pid[j]);
    last_.pulse[j] = angle_to_pulse(0.0f, config_.servo[j]);
  }
  aligned_ = false;
  align_count_ = 0;
  reset_us_ = now_us;
  holding_ = false;
  last_.status = kNotAligned;
  accumulate_alignment(top, base, now_us);
}

bool FlightController::reads_gravity(const ImuSample& s) const {
  if (!finite3(s.accel_mps2) || !finite3(s.gyro_radps)) return false;
  const float g = fmath::sqrt(dot(s.accel_mps2, s.accel_mps2)) / kStandardGravity_mps2;
  return fmath::abs(g - 1.0f) < config_.filter.accel_band_g;
}

bool FlightController::accumulate_alignment(const ImuSample& top, const ImuSample& base, uint32_t now_us) {
  if (!(top.fresh && base.fresh && reads_gravity(top) && reads_gravity(base))) {
    align_count_ = 0;
    return false;
  }
  const ImuSample* s[2] = {&top, &base};
  if (align_count_ == 0) {
    align_since_us_ = now_us;
    for (int i = 0; i < 2; ++i) {
      accel_sum_[i] = gyro_sum_[i] = Vec3{};
      gyro_min_[i] = gyro_max_[i] = s[i]->gyro_radps;
    }
  }
  for (int i = 0; i < 2; ++i) {
    const Vec3 g = s[i]->gyro_radps;
    accel_sum_[i] = accel_sum_[i] + s[i]->accel_mps2;
    gyro_sum_[i] = gyro_sum_[i] + g;
    gyro_min_[i] = {min2(gyro_min_[i].x, g.x), min2(gyro_min_[i].y, g.y), min2(gyro_min_[i].z, g.z)};
    gyro_max_[i] = {max2(gyro_max_[i].x, g.x), max2(gyro_max_[i].y, g.y), max2(gyro_max_[i].z, g.z)};
  }
  last_top_us_ = top.timestamp_us;
  last_base_us_ = base.timestamp_us;
  ++align_count_;
  if (now_us - align_since_us_ < config_.align_after_us) return false;
  if (!(gyro_at_rest(0) && gyro_at_rest(1)) && now_us - reset_us_ < config_.align_rest_wait_us) {
    align_count_ = 0;  // still moving: start the window again, to calibrate the gyros at rest
    return false;
  }
  return true;
}

bool FlightController::gyro_at_rest(int i) const {
  const Vec3 spread = gyro_max_[i] - gyro_min_[i];
  const float r = config_.rest_gyro_spread_radps;
  return spread.x < r && spread.y < r && spread.z < r;
}

void FlightController::align(uint32_t now_us, ControlOutput* out) {
  const float inv = 1.0f / static_cast<float>(align_count_);
  for (int i = 0; i < 2; ++i) {
    filter_[i] = AttitudeFilter(config_.filter);
    filter_[i].reset_from_accel(inv * accel_sum_[i], gyro_at_rest(i) ? inv * gyro_sum_[i] : Vec3{});
  }
  last_sample_us_[kTop] = last_top_us_;
  last_sample_us_[kBase] = last_base_us_;
  last_good_us_[kTop] = last_good_us_[kBase] = now_us;
  out->plate = filter_[kTop].euler();
  out->base = filter_[kBase].euler();
  out->plate_in_base = euler_from_quat(relative(filter_[kBase].attitude(), filter_[kTop].attitude()));
  ball_heights_B(config_.reference == LevelReference::kGravity ? out->plate : out->plate_in_base, config_.geometry,
                 out->ball_z_m);
  out->setpoint_z_m = setpoint_override_ ? setpoint_z_m_ : median3(out->ball_z_m[0], out->ball_z_m[1], out->ball_z_m[2]);
  // Each PID starts from the current output at the measured height: no jump, no derivative kick.
  for (int j = 0; j < kNumLegs; ++j) restart_pid(j, out->servo_angle_rad[j], *out);
  aligned_ = true;
  holding_ = false;
  align_count_ = 0;
}

void FlightController::restart_pid(int leg, float output, const ControlOutput& at) {
  const float e = at.setpoint_z_m - at.ball_z_m[leg];
  if (config_.error_mode == ErrorMode::kSigned) pid_[leg].reset(output, at.ball_z_m[leg], e);
  else pid_[leg].reset(output, -fmath::abs(e), fmath::abs(e));
}

uint32_t FlightController::repeats(Imu which, const ImuSample& s) {
  const Vec3& g = s.gyro_radps;
  const Vec3& a = s.accel_mps2;
  const Vec3& pg = previous_[which].gyro_radps;
  const Vec3& pa = previous_[which].accel_mps2;
  const bool same = g.x == pg.x && g.y == pg.y && g.z == pg.z && a.x == pa.x && a.y == pa.y && a.z == pa.z;
  repeats_[which] = same ? repeats_[which] + 1 : 0;
  previous_[which] = s;
  return repeats_[which];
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
    } else if (repeats(which, s) > config_.stuck_after_samples) {
      // The same six values again and again: a live sensor's noise never repeats them all, so
      // the registers have stopped changing. Not used; the IMU goes stale.
      status |= which == kTop ? kTopImuStuck : kBaseImuStuck;
      ++faults_.imu_stuck[which];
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

  const bool rocket = config_.reference == LevelReference::kRocket;
  if (!aligned_) {
    // Waiting to align: count bad samples, keep the servos slewing to neutral, and start once
    // both accelerometers have read 1 g for align_after.
    const ImuSample* samples[2] = {&top, &base};
    for (int which = 0; which < 2; ++which) {
      const ImuSample& s = *samples[which];
      if (s.fresh && (!finite3(s.gyro_radps) || !finite3(s.accel_mps2))) {
        out.status |= which == kTop ? kTopImuNan : kBaseImuNan;
        ++faults_.imu_nan[which];
      }
    }
    if (accumulate_alignment(top, base, now_us)) {
      align(now_us, &out);
    } else {
      out.status |= kNotAligned;
      ++faults_.unaligned_steps;
      const float step_rad = config_.safe_slew_radps * dt;
      for (int j = 0; j < kNumLegs; ++j) out.servo_angle_rad[j] -= fmath::clamp(out.servo_angle_rad[j], -step_rad, step_rad);
    }
  } else {
    bool top_accepted = false, base_accepted = false;
    out.status |= ingest(kTop, top, now_us, &top_accepted);
    out.status |= ingest(kBase, base, now_us, &base_accepted);
    out.plate = filter_[kTop].euler();
    out.base = filter_[kBase].euler();
    out.plate_in_base = euler_from_quat(relative(filter_[kBase].attitude(), filter_[kTop].attitude()));
    const Euler& level = rocket ? out.plate_in_base : out.plate;
    // The measurement needs the plate IMU, and in rocket mode the base IMU as well.
    const bool lost = (out.status & kTopImuStale) || (rocket && (out.status & kBaseImuStale));
    const bool accepted = top_accepted && (!rocket || base_accepted);

    if (lost) {
      // No trustworthy measurement: hold, then after safe_after slew to neutral.
      holding_ = true;
      uint32_t since_good = now_us - last_good_us_[kTop];
      if (rocket && now_us - last_good_us_[kBase] > since_good) since_good = now_us - last_good_us_[kBase];
      if (since_good > config_.safe_after_us) {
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
    } else if (!accepted) {
      // No new measurement this step (not fresh, or rejected): no new control action.
      out.status |= kHoldingOutput;
      ++faults_.held_steps;
      holding_ = true;
    } else {
      ball_heights_B(level, config_.geometry, out.ball_z_m);
      out.setpoint_z_m = setpoint_override_ ? setpoint_z_m_ : median3(out.ball_z_m[0], out.ball_z_m[1], out.ball_z_m[2]);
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
      if (config_.heave_centring_per_s > 0.0f) {
        // Equal crank motion is heave, which the IMUs cannot see: bleed its mean to zero.
        const float mean = (out.servo_angle_rad[0] + out.servo_angle_rad[1] + out.servo_angle_rad[2]) / 3.0f;
        const float delta = -fmath::clamp(config_.heave_centring_per_s * dt, 0.0f, 1.0f) * mean;
        for (int j = 0; j < kNumLegs; ++j) {
          pid_[j].shift(delta);
          out.servo_angle_rad[j] = pid_[j].output();
        }
      }
      holding_ = false;
    }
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
