#pragma once
// Fixed-size value types for the flight controller. Freestanding: no heap, no exceptions,
// no RTTI, no iostreams; only <stdint.h>-style fixed-width types.
//
// Scalar choice: float. The Cortex-M7 of the Teensy 4.1 has a double-precision FPU
// (FPv5-D16), but single-precision instructions are one cycle and half the register and
// memory traffic. The inputs are 16-bit IMU samples (gyro noise 0.005 deg/s/rtHz), the
// outputs are servo pulses quantised to about 0.5 us (~0.05 deg), so float's 24-bit mantissa
// (6e-8 relative) is far below every signal's resolution. The one place where precision
// accumulates, integrating the gyro for a whole flight, is checked against a double reference
// in tests/control (attitude_filter_test: 300 s at 200 Hz).

#include <stdint.h>

namespace stewie::control {

struct Vec3 {
  float x = 0.0f, y = 0.0f, z = 0.0f;
};

inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(float s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

/// Unit quaternion, w + xi + yj + zk, rotating body vectors into the reference frame.
struct Quat {
  float w = 1.0f, x = 0.0f, y = 0.0f, z = 0.0f;
};

/// The paper's Z-Y-X angles: R = Rz(yaw) Ry(pitch) Rx(roll). Radians.
struct Euler {
  float roll = 0.0f;   ///< theta_X
  float pitch = 0.0f;  ///< theta_Y
  float yaw = 0.0f;    ///< theta_Z
};

inline constexpr int kNumLegs = 3;
inline constexpr float kPi = 3.14159265358979f;
inline constexpr float kStandardGravity_mps2 = 9.80665f;

}  // namespace stewie::control
