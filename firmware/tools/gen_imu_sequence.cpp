// Generates a deterministic IMU sequence for the replay backends: a Altair-like flight seen by
// the two MPU6050s, with sensor bias and noise and injected faults.
//   gen_imu_sequence OUT.bin [seconds]
// Profile (times in s):
//   0-5 pad: rail at 3 deg pitch, at rest        5-8 boost: 12 g along the rocket axis, spin
//   8-end coast: near free fall (accelerometers read ~0), slow pitch-over
// Faults: top IMU NACKs 10.00-10.30 (dropout), top data not refreshed 12.00-12.05 (stale),
// top gyro x at its end stop at 14.00-14.01 (out of range).
// The plate is modelled rigidly on the base (open loop, 1 deg mounting offset): this file
// tests that two builds agree, not the closed loop.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "firmware/app/mpu6050.h"
#include "firmware/backends/replay/imu_record.h"

namespace {
using stewie::firmware::ImuRecord;

constexpr double kG = 9.80665;
constexpr double kDeg = M_PI / 180.0;

struct Rng {  // xorshift64*, fixed seed: the same file on every machine
  uint64_t s = 0x9E3779B97F4A7C15ull;
  double uniform() {
    s ^= s >> 12;
    s ^= s << 25;
    s ^= s >> 27;
    return static_cast<double>((s * 2685821657736338717ull) >> 11) * (1.0 / 9007199254740992.0);
  }
  double normal() {
    const double u1 = uniform() + 1e-300, u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
};

struct Q {
  double w = 1, x = 0, y = 0, z = 0;
};
Q mul(const Q& a, const Q& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
// World vector into the body frame: R^T v.
void to_body(const Q& q, const double v[3], double out[3]) {
  const Q p{0, v[0], v[1], v[2]};
  const Q r = mul(mul(Q{q.w, -q.x, -q.y, -q.z}, p), q);
  out[0] = r.x;
  out[1] = r.y;
  out[2] = r.z;
}
void encode(const double f[3], const double w[3], uint8_t raw[14]) {
  const stewie::control::Vec3 gyro{static_cast<float>(w[0]), static_cast<float>(w[1]), static_cast<float>(w[2])};
  const stewie::control::Vec3 accel{static_cast<float>(f[0]), static_cast<float>(f[1]), static_cast<float>(f[2])};
  stewie::firmware::encode_mpu6050(gyro, accel, raw);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT.bin [seconds]\n", argv[0]);
    return 2;
  }
  const double duration = argc > 2 ? std::atof(argv[2]) : 20.0;
  FILE* out = std::fopen(argv[1], "wb");
  if (!out) {
    std::fprintf(stderr, "%s: cannot write\n", argv[1]);
    return 2;
  }
  Rng rng;
  const double dt = stewie::firmware::kImuRecordPeriodUs * 1e-6;
  // Rocket attitude: 3 deg pitch on the rail.
  Q q{std::cos(1.5 * kDeg), 0, std::sin(1.5 * kDeg), 0};
  const Q mount{std::cos(0.5 * kDeg), std::sin(0.5 * kDeg), 0, 0};  // plate: +1 deg roll on the base
  const double bias_top[3] = {0.5 * kDeg, -0.3 * kDeg, 0.2 * kDeg};
  const double bias_base[3] = {-0.4 * kDeg, 0.6 * kDeg, 0.1 * kDeg};
  const double gyro_noise = 0.05 * kDeg, accel_noise = 0.004 * kG;  // rms over the 44 Hz DLPF band
  const int n = static_cast<int>(duration / dt + 0.5);
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    // Body rates and world acceleration of the rocket.
    double w_body[3] = {0, 0, 0};
    double a_world_up = 0.0;  // along the rocket axis, m/s^2 (besides gravity)
    bool coast = false;
    if (t >= 5.0 && t < 8.0) {
      a_world_up = 12.0 * kG;
      w_body[2] = 30.0 * kDeg;  // spin
      w_body[1] = 1.0 * kDeg;
    } else if (t >= 8.0) {
      coast = true;
      w_body[1] = 2.0 * kDeg;
    }
    // Specific force in the world frame: thrust acceleration minus gravity; in coast the
    // rocket falls freely with the payload, so the accelerometers read only drag (~0.05 g).
    double f_world[3];
    double axis_body[3] = {0, 0, 1}, axis_world[3];
    {
      const Q qa = mul(mul(q, Q{0, axis_body[0], axis_body[1], axis_body[2]}), Q{q.w, -q.x, -q.y, -q.z});
      axis_world[0] = qa.x;
      axis_world[1] = qa.y;
      axis_world[2] = qa.z;
    }
    for (int i = 0; i < 3; ++i) f_world[i] = a_world_up * axis_world[i] + (i == 2 ? kG : 0.0);
    if (coast) {
      for (int i = 0; i < 3; ++i) f_world[i] = -0.05 * kG * axis_world[i];
    }
    ImuRecord r;
    r.t_us = static_cast<uint32_t>(k) * stewie::firmware::kImuRecordPeriodUs;
    r.flags = stewie::firmware::kTopFresh | stewie::firmware::kBaseFresh;
    for (int imu = 0; imu < 2; ++imu) {
      const Q qi = imu == 0 ? mul(q, mount) : q;
      double f_b[3], w_b[3];
      to_body(qi, f_world, f_b);
      double w_rot[3];
      if (imu == 0) {  // rates in the plate frame: rotate by the mount
        to_body(mount, w_body, w_rot);
      } else {
        for (int i = 0; i < 3; ++i) w_rot[i] = w_body[i];
      }
      const double* bias = imu == 0 ? bias_top : bias_base;
      for (int i = 0; i < 3; ++i) {
        w_b[i] = w_rot[i] + bias[i] + gyro_noise * rng.normal();
        f_b[i] += accel_noise * rng.normal();
      }
      encode(f_b, w_b, imu == 0 ? r.top : r.base);
    }
    if (t >= 10.0 && t < 10.3) r.flags = static_cast<uint8_t>((r.flags & ~stewie::firmware::kTopFresh) | stewie::firmware::kTopNack);
    if (t >= 12.0 && t < 12.05) r.flags = static_cast<uint8_t>(r.flags & ~stewie::firmware::kTopFresh);
    if (t >= 14.0 && t < 14.01) {
      r.top[8] = 0x7F;
      r.top[9] = 0xFF;
    }
    uint8_t buf[stewie::firmware::kImuRecordBytes];
    stewie::firmware::encode_imu_record(r, buf);
    std::fwrite(buf, 1, sizeof buf, out);
    // Propagate the rocket attitude with the body rate (exact for a constant rate over dt).
    const double wn = std::sqrt(w_body[0] * w_body[0] + w_body[1] * w_body[1] + w_body[2] * w_body[2]);
    if (wn > 0) {
      const double h = 0.5 * wn * dt, s = std::sin(h) / wn;
      q = mul(q, Q{std::cos(h), w_body[0] * s, w_body[1] * s, w_body[2] * s});
    }
  }
  std::fclose(out);
  return 0;
}
