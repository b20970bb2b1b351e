#include "firmware/backends/replay/replay_hal.h"

#include <string.h>

#include "firmware/app/mpu6050.h"

namespace stewie::firmware {
namespace {
uint32_t bits(float f) {
  uint32_t u;
  memcpy(&u, &f, sizeof u);
  return u;
}
}  // namespace

bool ReplayHal::advance_to(uint32_t tick_ms) {
  now_us_ = tick_ms * 1000u;
  // Load records until the one whose time window contains now.
  while (!ended_ && (!have_record_ || record_.t_us + kImuRecordPeriodUs <= now_us_)) {
    uint8_t buf[kImuRecordBytes];
    if (fread(buf, 1, kImuRecordBytes, in_) != kImuRecordBytes) {
      ended_ = true;
      break;
    }
    record_ = decode_imu_record(buf);
    have_record_ = true;
    top_consumed_ = base_consumed_ = false;
  }
  return !ended_;
}

bool ReplayHal::i2c_read(uint8_t address, uint8_t reg, uint8_t* data, uint32_t length) {
  if (!have_record_) return false;
  const bool top = address == kMpuAddressLow;
  if (record_.flags & (top ? kTopNack : kBaseNack)) return false;
  bool& consumed = top ? top_consumed_ : base_consumed_;
  if (reg == kRegIntStatus && length == 1) {
    // Data ready once per record, if the record says the sensor produced fresh data.
    data[0] = (!consumed && (record_.flags & (top ? kTopFresh : kBaseFresh))) ? 0x01 : 0x00;
    return true;
  }
  if (reg == kRegAccelXoutH && length == 14) {
    memcpy(data, top ? record_.top : record_.base, 14);
    consumed = true;
    return true;
  }
  return false;
}

bool ReplayHal::i2c_write(uint8_t, uint8_t, uint8_t) { return true; }

void ReplayHal::pwm_write(uint8_t channel, uint32_t pulse_ticks) {
  fprintf(out_, "pwm %lu %u %lu\n", static_cast<unsigned long>(now_us_), channel,
          static_cast<unsigned long>(pulse_ticks));
}

void ReplayHal::log(const LogRecord& r) {
  fprintf(out_, "log %lu %08lx %lu %lu %lu", static_cast<unsigned long>(r.time_us), static_cast<unsigned long>(r.status),
          static_cast<unsigned long>(r.pulse_ticks[0]), static_cast<unsigned long>(r.pulse_ticks[1]),
          static_cast<unsigned long>(r.pulse_ticks[2]));
  // Floats as their bit patterns: the host and the Cortex-M7 outputs are compared byte for byte.
  const float values[] = {r.servo_angle_rad[0], r.servo_angle_rad[1], r.servo_angle_rad[2], r.plate_roll_rad,
                          r.plate_pitch_rad, r.base_roll_rad, r.base_pitch_rad};
  for (float v : values) fprintf(out_, " %08lx", static_cast<unsigned long>(bits(v)));
  const float* imu[] = {r.top_gyro_radps, r.top_accel_mps2, r.base_gyro_radps, r.base_accel_mps2};
  for (const float* v : imu)
    for (int i = 0; i < 3; ++i) fprintf(out_, " %08lx", static_cast<unsigned long>(bits(v[i])));
  fprintf(out_, " %lu\n", static_cast<unsigned long>(r.fault_total));
}

void ReplayHal::write_fault_summary(const control::FaultCounters& f) {
  fprintf(out_, "faults steps=%lu stale=%lu,%lu nan=%lu,%lu range=%lu,%lu saturated=%lu deadline=%lu held=%lu safe=%lu\n",
          (unsigned long)f.steps, (unsigned long)f.imu_stale[0], (unsigned long)f.imu_stale[1],
          (unsigned long)f.imu_nan[0], (unsigned long)f.imu_nan[1], (unsigned long)f.imu_range[0],
          (unsigned long)f.imu_range[1], (unsigned long)f.output_saturated, (unsigned long)f.deadline_missed,
          (unsigned long)f.held_steps, (unsigned long)f.safe_steps);
}

}  // namespace stewie::firmware
