#pragma once
// MPU6050 driver over the HAL's I2C: configuration at start, then one burst read of the
// 14 data bytes (accel, temperature, gyro) per sample, converted to SI.

#include "control/flight_controller.h"
#include "firmware/hal/hal.h"

namespace stewie::firmware {

inline constexpr uint8_t kMpuAddressLow = 0x68;   // AD0 low: top plate
inline constexpr uint8_t kMpuAddressHigh = 0x69;  // AD0 high: base plate

// Register map (MPU-6000/6050 Register Map rev 4.2).
inline constexpr uint8_t kRegSmplrtDiv = 0x19;
inline constexpr uint8_t kRegConfig = 0x1A;
inline constexpr uint8_t kRegGyroConfig = 0x1B;
inline constexpr uint8_t kRegAccelConfig = 0x1C;
inline constexpr uint8_t kRegIntStatus = 0x3A;
inline constexpr uint8_t kRegAccelXoutH = 0x3B;
inline constexpr uint8_t kRegPwrMgmt1 = 0x6B;

/// Full scales used in flight: +-16 g (2048 LSB/g) and +-2000 deg/s (16.4 LSB per deg/s).
inline constexpr float kAccelLsbPerG = 2048.0f;
inline constexpr float kGyroLsbPerDegps = 16.4f;

/// Converts the 14 data bytes (big-endian, from ACCEL_XOUT_H) to an ImuSample. A reading at
/// the ADC's end stop (-32768 or 32767) is clipped, and is mapped just beyond full scale so
/// the controller's range check sees it.
control::ImuSample decode_mpu6050(const uint8_t raw[14], uint32_t timestamp_us);

/// The inverse, for simulated sensors: SI values to the 14 register bytes, rounded to the ADC's
/// counts and clipped at its end stops as the real sensor is. Temperature reads 0.
void encode_mpu6050(const control::Vec3& gyro_radps, const control::Vec3& accel_mps2, uint8_t raw[14]);

class Mpu6050 {
 public:
  Mpu6050(Hal& hal, uint8_t address) : hal_(hal), address_(address) {}
  /// Wakes the sensor and sets +-16 g, +-2000 deg/s, DLPF 44 Hz, 1 kHz sampling.
  bool configure();
  /// Reads a sample if the data-ready flag is set; `fresh` is false otherwise (or on NACK).
  control::ImuSample read();
  uint32_t bus_errors() const { return bus_errors_; }

 private:
  Hal& hal_;
  uint8_t address_;
  control::ImuSample last_;
  uint32_t bus_errors_ = 0;
};

}  // namespace stewie::firmware
