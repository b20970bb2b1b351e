#pragma once
// The hardware abstraction layer: the flight application touches the world only through
// this interface (after ArduPilot's AP_HAL). Backends: teensy41 (the board), replay (samples
// from a file: the host and QEMU builds), sim (the simulator drives it).
// No heap, no exceptions, no RTTI: plain virtual calls on an object the backend owns.

#include <stdint.h>

namespace stewie::firmware {

/// One line of the flight log (written at the logging rate).
struct LogRecord {
  uint32_t time_us;
  uint32_t status;
  uint32_t pulse_ticks[3];
  float servo_angle_rad[3];
  float plate_roll_rad, plate_pitch_rad;
  float base_roll_rad, base_pitch_rad;
  float top_gyro_radps[3], top_accel_mps2[3];    ///< the latest samples, as the paper logged them
  float base_gyro_radps[3], base_accel_mps2[3];
  uint32_t fault_total;  ///< sum of all fault counters
};

class Hal {
 public:
  /// Monotonic microseconds since start (wraps at 2^32).
  virtual uint32_t micros() = 0;
  /// I2C register read; false on NACK or bus error.
  virtual bool i2c_read(uint8_t address, uint8_t reg, uint8_t* data, uint32_t length) = 0;
  /// I2C register write; false on NACK.
  virtual bool i2c_write(uint8_t address, uint8_t reg, uint8_t value) = 0;
  /// Sets a servo channel's pulse width, in ticks of the PWM timer (ServoCalibration::tick_us).
  virtual void pwm_write(uint8_t channel, uint32_t pulse_ticks) = 0;
  /// Appends a record to the flight log (SD card on the board).
  virtual void log(const LogRecord& record) = 0;

 protected:
  ~Hal() = default;  // never deleted through the interface (no heap)
};

}  // namespace stewie::firmware
