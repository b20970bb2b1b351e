#pragma once
// The simulator's HAL: the dynamics side sets the clock and the two IMUs' true rates and
// specific forces; the flight application reads them through the real MPU6050 driver (register
// encoding, rounding, clipping) and its servo pulses come back for the simulated servos.
// Controller-in-the-loop runs put the very code that flies between a simulator and this HAL.

#include "firmware/app/mpu6050.h"
#include "firmware/hal/hal.h"

namespace stewie::firmware {

class SimHal final : public Hal {
 public:
  void set_time_us(uint32_t t) { now_us_ = t; }
  /// A new sample from the IMU at `address` (0x68 top, 0x69 base): fresh until read.
  void set_imu(uint8_t address, const control::Vec3& gyro_radps, const control::Vec3& accel_mps2);
  /// The same with the registers already encoded (encode_mpu6050): how processor-in-the-loop
  /// runs hand the sample over (firmware/backends/lockstep).
  void set_imu_registers(uint8_t address, const uint8_t raw[14]);
  /// An IMU that stops answering on the bus (a dropout), or answers again.
  void set_imu_offline(uint8_t address, bool offline) { imu(address).offline = offline; }
  /// An IMU whose registers stop changing while it still flags new data (a stuck sensor).
  void set_imu_stuck(uint8_t address, bool stuck) { imu(address).stuck = stuck; }
  /// A noisy bus: every third transaction with this IMU fails (NACK): a third of the reads are lost.
  void set_imu_bus_errors(uint8_t address, bool errors) { imu(address).bus_errors = errors; }

  uint32_t pulse_ticks(uint8_t channel) const { return pulse_ticks_[channel]; }
  const LogRecord& last_log() const { return last_log_; }
  uint32_t log_count() const { return logs_; }

  uint32_t micros() override { return now_us_; }
  bool i2c_read(uint8_t address, uint8_t reg, uint8_t* data, uint32_t length) override;
  bool i2c_write(uint8_t address, uint8_t reg, uint8_t value) override;
  void pwm_write(uint8_t channel, uint32_t pulse_ticks) override { pulse_ticks_[channel] = pulse_ticks; }
  void log(const LogRecord& record) override {
    last_log_ = record;
    ++logs_;
  }

 private:
  struct Imu {
    uint8_t registers[14] = {};
    bool fresh = false;
    bool offline = false;
    bool stuck = false;
    bool bus_errors = false;
    uint32_t transactions = 0;
  };
  Imu& imu(uint8_t address) { return address == kMpuAddressLow ? imus_[0] : imus_[1]; }

  uint32_t now_us_ = 0;
  Imu imus_[2];
  uint32_t pulse_ticks_[3] = {0, 0, 0};
  LogRecord last_log_ = {};
  uint32_t logs_ = 0;
};

}  // namespace stewie::firmware
