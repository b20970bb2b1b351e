#pragma once
// An MPU6050 as the simulator sees it: the physics between the true motion and the register
// counts. The firmware's side (register encoding, clipping at full scale, the driver) is the
// real code in firmware/app/mpu6050.*; this is what happens before it, inside the chip:
//
//   measured = DLPF( true + bias + white noise ),  sampled at sample_hz (1 kHz with the DLPF on)
//
// - bias: a constant per axis, drawn once per run uniformly in +-gyro_bias / +-accel_bias
//   (the zero-rate and zero-g offsets);
// - white noise of the datasheet's spectral density, generated at the sample rate;
// - DLPF: a second-order Butterworth low-pass at dlpf_hz (the MPU6050's DLPF_CFG = 3 is 44 Hz
//   with 4.9 ms delay; this filter's low-frequency group delay is sqrt(2) / (2 pi fc) = 5.1 ms).
// Range clipping and quantisation happen in the register encoding (encode_mpu6050).
// The random numbers come from a seeded 64-bit Mersenne Twister through Box-Muller, so a seed
// gives the same run everywhere.

#include <Eigen/Core>
#include <cstdint>
#include <random>

namespace stewie::dynamics {

struct ImuSpec {
  Eigen::Vector3d p_mount_m = Eigen::Vector3d::Zero();  ///< in its body's frame, from the body's origin
  double gyro_noise_radps_per_rthz = 0.0;   ///< MPU6050: 0.005 deg/s/rtHz
  double accel_noise_mps2_per_rthz = 0.0;   ///< MPU6050: 400 ug/rtHz
  double gyro_bias_radps = 0.0;             ///< bias bound per axis
  double accel_bias_mps2 = 0.0;
  double dlpf_hz = 0.0;                     ///< 0: no filter
  double sample_hz = 1000.0;
};

/// The MPU6050 datasheet's figures (rev 3.4): noise 0.005 deg/s/rtHz and 400 ug/rtHz, DLPF
/// 44 Hz, 1 kHz; biases 2 deg/s and 10 mg, ASSUMPTION: a typical unit (the datasheet's
/// tolerances are +-20 deg/s and +-50 mg before any calibration).
ImuSpec mpu6050_spec();

/// A second-order Butterworth low-pass (bilinear transform, prewarped), one per axis.
class LowPass2 {
 public:
  LowPass2() = default;
  LowPass2(double cutoff_hz, double sample_hz);
  /// Starts at rest at `x` (no transient from zero).
  void reset(const Eigen::Vector3d& x);
  Eigen::Vector3d step(const Eigen::Vector3d& x);

 private:
  double b0_ = 1, b1_ = 0, b2_ = 0, a1_ = 0, a2_ = 0;
  Eigen::Vector3d z1_ = Eigen::Vector3d::Zero(), z2_ = Eigen::Vector3d::Zero();  // transposed direct form II
};

class ImuModel {
 public:
  ImuModel(const ImuSpec& spec, uint64_t seed);

  struct Reading {
    Eigen::Vector3d gyro_radps;
    Eigen::Vector3d accel_mps2;
  };
  /// One internal sample (call at sample_hz) from the true rate and specific force in the
  /// sensor's axes. The first call starts the filters at rest there.
  Reading sample(const Eigen::Vector3d& w_true, const Eigen::Vector3d& f_true);

  const Eigen::Vector3d& gyro_bias_radps() const { return gyro_bias_; }
  const Eigen::Vector3d& accel_bias_mps2() const { return accel_bias_; }
  const ImuSpec& spec() const { return spec_; }

 private:
  Eigen::Vector3d gaussian3();

  ImuSpec spec_;
  std::mt19937_64 rng_;
  Eigen::Vector3d gyro_bias_, accel_bias_;
  double gyro_sigma_, accel_sigma_;
  LowPass2 gyro_lp_, accel_lp_;
  bool started_ = false;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace stewie::dynamics
