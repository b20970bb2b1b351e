#include "firmware/app/mpu6050.h"

namespace stewie::firmware {
namespace {
constexpr float kDegToRad = control::kPi / 180.0f;  // the same float as 0.0174532925199f

int16_t be16(const uint8_t* p) { return static_cast<int16_t>(static_cast<uint16_t>(p[0] << 8 | p[1])); }
float clipped_or_value(int16_t v) {
  // An end-stop reading means "at least full scale": push it past the range check.
  if (v == 32767 || v == -32768) return static_cast<float>(v) * 1.01f;
  return static_cast<float>(v);
}
}  // namespace

control::ImuSample decode_mpu6050(const uint8_t raw[14], uint32_t timestamp_us) {
  control::ImuSample s;
  const float a = control::kStandardGravity_mps2 / kAccelLsbPerG;
  const float g = kDegToRad / kGyroLsbPerDegps;
  s.accel_mps2 = {a * clipped_or_value(be16(raw + 0)), a * clipped_or_value(be16(raw + 2)),
                  a * clipped_or_value(be16(raw + 4))};
  s.gyro_radps = {g * clipped_or_value(be16(raw + 8)), g * clipped_or_value(be16(raw + 10)),
                  g * clipped_or_value(be16(raw + 12))};
  s.timestamp_us = timestamp_us;
  s.fresh = true;
  return s;
}

void encode_mpu6050(const control::Vec3& gyro_radps, const control::Vec3& accel_mps2, uint8_t raw[14]) {
  auto put = [](uint8_t* p, float counts) {
    const float r = counts >= 0.0f ? counts + 0.5f : counts - 0.5f;
    const int32_t v = r > 32767.0f ? 32767 : (r < -32768.0f ? -32768 : static_cast<int32_t>(r));
    const uint16_t u = static_cast<uint16_t>(static_cast<int16_t>(v));
    p[0] = static_cast<uint8_t>(u >> 8);
    p[1] = static_cast<uint8_t>(u & 0xFF);
  };
  const float a = kAccelLsbPerG / control::kStandardGravity_mps2;
  const float g = kGyroLsbPerDegps / kDegToRad;
  put(raw + 0, accel_mps2.x * a);
  put(raw + 2, accel_mps2.y * a);
  put(raw + 4, accel_mps2.z * a);
  put(raw + 6, 0.0f);
  put(raw + 8, gyro_radps.x * g);
  put(raw + 10, gyro_radps.y * g);
  put(raw + 12, gyro_radps.z * g);
}

bool Mpu6050::configure() {
  bool ok = hal_.i2c_write(address_, kRegPwrMgmt1, 0x01);  // wake, PLL on gyro X
  ok = hal_.i2c_write(address_, kRegConfig, 0x03) && ok;   // DLPF 44 Hz
  ok = hal_.i2c_write(address_, kRegSmplrtDiv, 0x00) && ok;  // 1 kHz
  ok = hal_.i2c_write(address_, kRegGyroConfig, 0x18) && ok;  // +-2000 deg/s
  ok = hal_.i2c_write(address_, kRegAccelConfig, 0x18) && ok; // +-16 g
  if (!ok) ++bus_errors_;
  return ok;
}

control::ImuSample Mpu6050::read() {
  uint8_t status = 0;
  uint8_t raw[14];
  control::ImuSample s = last_;
  s.fresh = false;
  if (!hal_.i2c_read(address_, kRegIntStatus, &status, 1)) {
    ++bus_errors_;
    return s;
  }
  if (!(status & 0x01)) return s;  // no new data since the last read
  if (!hal_.i2c_read(address_, kRegAccelXoutH, raw, 14)) {
    ++bus_errors_;
    return s;
  }
  last_ = decode_mpu6050(raw, hal_.micros());
  return last_;
}

}  // namespace stewie::firmware
