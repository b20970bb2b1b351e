#pragma once
// The flight application: four tasks around the shared controller. The backend's scheduler
// (FreeRTOS on the board, a SysTick rate-group loop under QEMU, a plain loop on the host)
// calls them at these rates:
//   imu_task      200 Hz  read both MPU6050s
//   control_task  200 Hz  one FlightController step (right after imu_task)
//   servo_task     50 Hz  write the three pulses (one 20 ms servo frame)
//   log_task       50 Hz  append a LogRecord

#include "control/flight_controller.h"
#include "firmware/app/mpu6050.h"
#include "firmware/hal/hal.h"

namespace stewie::firmware {

inline constexpr uint32_t kImuPeriodUs = 5000;
inline constexpr uint32_t kControlPeriodUs = 5000;
inline constexpr uint32_t kServoPeriodUs = 20000;
inline constexpr uint32_t kLogPeriodUs = 20000;

/// A fault-injection point between the IMU driver and the controller (as PX4's failure
/// injection): null in flight; the simulator uses it to hand the controller samples no register
/// can hold (NaN). It may modify the two samples in place.
struct ImuTap {
  void (*fn)(void* context, control::ImuSample* top, control::ImuSample* base);
  void* context;
};

class FlightApp {
 public:
  FlightApp(Hal& hal, const control::ControllerConfig& config);

  /// Configures the IMUs, waits for a first sample of each and resets the controller.
  void start();
  void imu_task();
  void control_task();
  void servo_task();
  void log_task();

  void set_imu_tap(const ImuTap* tap) { tap_ = tap; }
  /// A ground-test command (tuning): a fixed set-point for every leg, or the median again.
  void set_setpoint_override(bool on, float z_m) { controller_.set_setpoint_override(on, z_m); }
  const control::ControlOutput& output() const { return output_; }
  uint32_t imu_bus_errors(int which) const { return which == 0 ? top_imu_.bus_errors() : base_imu_.bus_errors(); }
  const control::FlightController& controller() const { return controller_; }

 private:
  Hal& hal_;
  Mpu6050 top_imu_;
  Mpu6050 base_imu_;
  control::FlightController controller_;
  control::ImuSample top_;
  control::ImuSample base_;
  control::ControlOutput output_;
  const ImuTap* tap_ = nullptr;
};

/// Optional hooks around each control step (the QEMU backend times it with them).
struct ControlProbe {
  void (*before)(void* context);
  void (*after)(void* context);
  void* context;
};

/// Rate-group dispatch on a 1 ms tick, shared by the QEMU and host backends so both call the
/// tasks in exactly the same order: at each tick, imu then control (every 5), then servo and
/// log (every 20).
void run_tasks_for_tick(FlightApp& app, uint32_t tick_ms, const ControlProbe* probe = nullptr);

}  // namespace stewie::firmware
