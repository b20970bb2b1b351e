#pragma once
// The Teensy 4.1 backend of the HAL: Wire for the two MPU6050s, 50 Hz PWM for the servos,
// the built-in SD card for the flight log, micros() for the clock.
#include <Arduino.h>
#include <SD.h>
#include <Wire.h>

#include "firmware/hal/hal.h"

namespace stewie::firmware {

// Servo signal pins (PWM-capable, FlexPWM): leg1, leg2, leg3.
inline constexpr uint8_t kServoPins[3] = {2, 3, 4};
// analogWrite at 50 Hz with 16-bit resolution: one count is 20000 / 65536 us.
inline constexpr float kPwmTickUs = 20000.0f / 65536.0f;

class TeensyHal final : public Hal {
 public:
  bool begin() {
    Wire.begin();
    Wire.setClock(400000);
    analogWriteResolution(16);
    for (uint8_t pin : kServoPins) analogWriteFrequency(pin, 50.0f);
    sd_ok_ = SD.begin(BUILTIN_SDCARD);
    if (sd_ok_) log_ = SD.open("flight.bin", FILE_WRITE);
    return sd_ok_;
  }
  uint32_t micros() override { return ::micros(); }
  bool i2c_read(uint8_t address, uint8_t reg, uint8_t* data, uint32_t length) override {
    Wire.beginTransmission(address);
    Wire.write(reg);
    if (Wire.endTransmission(false) != 0) return false;
    if (Wire.requestFrom(address, static_cast<uint8_t>(length)) != length) return false;
    for (uint32_t i = 0; i < length; ++i) data[i] = static_cast<uint8_t>(Wire.read());
    return true;
  }
  bool i2c_write(uint8_t address, uint8_t reg, uint8_t value) override {
    Wire.beginTransmission(address);
    Wire.write(reg);
    Wire.write(value);
    return Wire.endTransmission() == 0;
  }
  void pwm_write(uint8_t channel, uint32_t pulse_ticks) override { analogWrite(kServoPins[channel], pulse_ticks); }
  void log(const LogRecord& r) override {
    if (!log_) return;
    log_.write(reinterpret_cast<const uint8_t*>(&r), sizeof r);
    if (++records_ % 50 == 0) log_.flush();  // once a second: a power loss costs at most 1 s
  }

 private:
  bool sd_ok_ = false;
  File log_;
  uint32_t records_ = 0;
};

}  // namespace stewie::firmware
