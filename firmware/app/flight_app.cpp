#include "firmware/app/flight_app.h"

namespace stewie::firmware {

FlightApp::FlightApp(Hal& hal, const control::ControllerConfig& config)
    : hal_(hal), top_imu_(hal, kMpuAddressLow), base_imu_(hal, kMpuAddressHigh), controller_(config) {}

void FlightApp::start() {
  top_imu_.configure();
  base_imu_.configure();
  top_ = top_imu_.read();
  base_ = base_imu_.read();
  controller_.reset(top_, base_, hal_.micros());
  output_ = controller_.step(top_, base_, hal_.micros() + kControlPeriodUs);
}

void FlightApp::imu_task() {
  top_ = top_imu_.read();
  base_ = base_imu_.read();
  if (tap_) tap_->fn(tap_->context, &top_, &base_);
}

void FlightApp::control_task() { output_ = controller_.step(top_, base_, hal_.micros()); }

void FlightApp::servo_task() {
  for (uint8_t j = 0; j < control::kNumLegs; ++j) hal_.pwm_write(j, output_.pulse[j].ticks);
}

void FlightApp::log_task() {
  LogRecord r;
  r.time_us = hal_.micros();
  r.status = output_.status;
  for (int j = 0; j < control::kNumLegs; ++j) {
    r.pulse_ticks[j] = output_.pulse[j].ticks;
    r.servo_angle_rad[j] = output_.servo_angle_rad[j];
  }
  r.plate_roll_rad = output_.plate.roll;
  r.plate_pitch_rad = output_.plate.pitch;
  r.base_roll_rad = output_.base.roll;
  r.base_pitch_rad = output_.base.pitch;
  auto copy = [](control::Vec3 v, float out[3]) {
    out[0] = v.x;
    out[1] = v.y;
    out[2] = v.z;
  };
  copy(top_.gyro_radps, r.top_gyro_radps);
  copy(top_.accel_mps2, r.top_accel_mps2);
  copy(base_.gyro_radps, r.base_gyro_radps);
  copy(base_.accel_mps2, r.base_accel_mps2);
  const control::FaultCounters& f = controller_.faults();
  r.fault_total = f.imu_stale[0] + f.imu_stale[1] + f.imu_nan[0] + f.imu_nan[1] + f.imu_range[0] +
                  f.imu_range[1] + f.imu_stuck[0] + f.imu_stuck[1] + f.output_saturated + f.deadline_missed;
  hal_.log(r);
}

void run_tasks_for_tick(FlightApp& app, uint32_t tick_ms, const ControlProbe* probe) {
  if (tick_ms % (kImuPeriodUs / 1000) == 0) app.imu_task();
  if (tick_ms % (kControlPeriodUs / 1000) == 0) {
    if (probe) probe->before(probe->context);
    app.control_task();
    if (probe) probe->after(probe->context);
  }
  if (tick_ms % (kServoPeriodUs / 1000) == 0) app.servo_task();
  if (tick_ms % (kLogPeriodUs / 1000) == 0) app.log_task();
}

}  // namespace stewie::firmware
