#include "firmware/backends/host/sim_hal.h"

#include <string.h>

namespace stewie::firmware {

void SimHal::set_imu(uint8_t address, const control::Vec3& gyro_radps, const control::Vec3& accel_mps2) {
  uint8_t raw[14];
  encode_mpu6050(gyro_radps, accel_mps2, raw);
  set_imu_registers(address, raw);
}

void SimHal::set_imu_registers(uint8_t address, const uint8_t raw[14]) {
  Imu& s = imu(address);
  if (!s.stuck) memcpy(s.registers, raw, 14);
  s.fresh = true;
}

bool SimHal::i2c_read(uint8_t address, uint8_t reg, uint8_t* data, uint32_t length) {
  if (address != kMpuAddressLow && address != kMpuAddressHigh) return false;
  Imu& s = imu(address);
  if (s.offline) return false;
  if (s.bus_errors && (++s.transactions % 3 == 0)) return false;
  if (reg == kRegIntStatus && length == 1) {
    data[0] = s.fresh ? 0x01 : 0x00;
    return true;
  }
  if (reg == kRegAccelXoutH && length == 14) {
    memcpy(data, s.registers, 14);
    s.fresh = false;
    return true;
  }
  return false;
}

bool SimHal::i2c_write(uint8_t address, uint8_t, uint8_t) {
  return (address == kMpuAddressLow || address == kMpuAddressHigh) && !imu(address).offline;
}

}  // namespace stewie::firmware
