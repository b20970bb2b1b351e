#pragma once
// A HAL that replays an IMU sequence file and writes what the application commands to an
// output file, through C stdio: glibc on the host, newlib's semihosting under QEMU. The clock
// is the replay's own (set by the backend's tick), so both runs see identical times.

#include <stdio.h>

#include "firmware/backends/replay/imu_record.h"
#include "control/flight_controller.h"
#include "firmware/hal/hal.h"

namespace stewie::firmware {

class ReplayHal final : public Hal {
 public:
  /// `in` holds ImuRecords; `out` receives one text line per servo write and per log record.
  ReplayHal(FILE* in, FILE* out) : in_(in), out_(out) {}

  /// Advances the replay clock to tick_ms (1 ms ticks) and loads the record due then.
  /// Returns false when the sequence has ended.
  bool advance_to(uint32_t tick_ms);

  uint32_t micros() override { return now_us_; }
  bool i2c_read(uint8_t address, uint8_t reg, uint8_t* data, uint32_t length) override;
  bool i2c_write(uint8_t address, uint8_t reg, uint8_t value) override;
  void pwm_write(uint8_t channel, uint32_t pulse_ticks) override;
  void log(const LogRecord& record) override;

  /// Appends the controller's fault counters as the output's last line.
  void write_fault_summary(const control::FaultCounters& f);

 private:
  FILE* in_;
  FILE* out_;
  uint32_t now_us_ = 0;
  ImuRecord record_;
  bool have_record_ = false;
  bool ended_ = false;
  bool top_consumed_ = false;
  bool base_consumed_ = false;
};

}  // namespace stewie::firmware
