#pragma once
// The IMU sequence file both replay backends read: one 33-byte record per 5 ms,
//   uint32 t_us (little-endian) | uint8 flags | 14 bytes top MPU6050 | 14 bytes base MPU6050
// flags: bit0 top has fresh data, bit1 top NACKs, bit2 base fresh, bit3 base NACKs.
// The 14 bytes are the sensor's own registers from ACCEL_XOUT_H, big-endian, as on the wire.

#include <stdint.h>

namespace stewie::firmware {

inline constexpr uint32_t kImuRecordBytes = 33;
inline constexpr uint32_t kImuRecordPeriodUs = 5000;

struct ImuRecord {
  uint32_t t_us = 0;
  uint8_t flags = 0;
  uint8_t top[14] = {};
  uint8_t base[14] = {};
};

enum ImuRecordFlags : uint8_t { kTopFresh = 1, kTopNack = 2, kBaseFresh = 4, kBaseNack = 8 };

inline void encode_imu_record(const ImuRecord& r, uint8_t out[kImuRecordBytes]) {
  for (int i = 0; i < 4; ++i) out[i] = static_cast<uint8_t>(r.t_us >> (8 * i));
  out[4] = r.flags;
  for (int i = 0; i < 14; ++i) out[5 + i] = r.top[i];
  for (int i = 0; i < 14; ++i) out[19 + i] = r.base[i];
}

inline ImuRecord decode_imu_record(const uint8_t in[kImuRecordBytes]) {
  ImuRecord r;
  r.t_us = static_cast<uint32_t>(in[0]) | static_cast<uint32_t>(in[1]) << 8 | static_cast<uint32_t>(in[2]) << 16 |
           static_cast<uint32_t>(in[3]) << 24;
  r.flags = in[4];
  for (int i = 0; i < 14; ++i) r.top[i] = in[5 + i];
  for (int i = 0; i < 14; ++i) r.base[i] = in[19 + i];
  return r;
}

}  // namespace stewie::firmware
