#include "dynamics/imu_model.h"

#include <cmath>
#include <stdexcept>

#include "geometry/units.h"

namespace stewie::dynamics {
using Eigen::Vector3d;

ImuSpec mpu6050_spec() {
  ImuSpec s;
  s.gyro_noise_radps_per_rthz = units::deg_to_rad(0.005);
  s.accel_noise_mps2_per_rthz = units::gee_to_mps2(400e-6);  // 400 ug/sqrt(Hz)
  s.gyro_bias_radps = units::deg_to_rad(2.0);
  s.accel_bias_mps2 = units::gee_to_mps2(0.010);  // 10 mg
  s.dlpf_hz = 44.0;
  s.sample_hz = 1000.0;
  return s;
}

LowPass2::LowPass2(double fc, double fs) {
  if (!(fc > 0.0 && fc < 0.5 * fs)) throw std::invalid_argument("LowPass2: the cutoff must lie between 0 and half the sample rate");
  // Analogue prototype H(s) = w^2 / (s^2 + sqrt(2) w s + w^2), w prewarped so the -3 dB point
  // lands on fc after the bilinear map s = 2 fs (z - 1) / (z + 1).
  const double k = std::tan(units::kPi * fc / fs);
  const double norm = 1.0 / (1.0 + std::sqrt(2.0) * k + k * k);
  b0_ = k * k * norm;
  b1_ = 2.0 * b0_;
  b2_ = b0_;
  a1_ = 2.0 * (k * k - 1.0) * norm;
  a2_ = (1.0 - std::sqrt(2.0) * k + k * k) * norm;
}

void LowPass2::reset(const Vector3d& x) {
  // The steady state of the transposed direct form II at a constant input x (DC gain 1).
  z1_ = x - b0_ * x;
  z2_ = b2_ * x - a2_ * x;
}

Vector3d LowPass2::step(const Vector3d& x) {
  const Vector3d y = b0_ * x + z1_;
  z1_ = b1_ * x - a1_ * y + z2_;
  z2_ = b2_ * x - a2_ * y;
  return y;
}

ImuModel::ImuModel(const ImuSpec& spec, uint64_t seed) : spec_(spec), rng_(seed) {
  if (!(spec.sample_hz > 0.0)) throw std::invalid_argument("ImuModel: the sample rate must be positive");
  // Drawn by hand from the engine's bits rather than by the distribution, whose algorithm the
  // standard leaves to the library: a seed then means the same biases on every platform.
  auto uniform = [this] { return (static_cast<double>(rng_() >> 11) * 0x1.0p-53) * 2.0 - 1.0; };
  gyro_bias_ = Vector3d(uniform(), uniform(), uniform()) * spec.gyro_bias_radps;
  accel_bias_ = Vector3d(uniform(), uniform(), uniform()) * spec.accel_bias_mps2;
  // White noise of one-sided density N sampled at fs has the variance N^2 fs / 2.
  gyro_sigma_ = spec.gyro_noise_radps_per_rthz * std::sqrt(0.5 * spec.sample_hz);
  accel_sigma_ = spec.accel_noise_mps2_per_rthz * std::sqrt(0.5 * spec.sample_hz);
  if (spec.dlpf_hz > 0.0) {
    gyro_lp_ = LowPass2(spec.dlpf_hz, spec.sample_hz);
    accel_lp_ = LowPass2(spec.dlpf_hz, spec.sample_hz);
  }
}

Vector3d ImuModel::gaussian3() {
  Vector3d g;
  for (int i = 0; i < 3; ++i) {
    if (has_spare_) {
      g[i] = spare_;
      has_spare_ = false;
      continue;
    }
    // Box-Muller on two uniforms in (0, 1].
    const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * 0x1.0p-53;
    const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    g[i] = r * std::cos(2.0 * units::kPi * u2);
    spare_ = r * std::sin(2.0 * units::kPi * u2);
    has_spare_ = true;
  }
  return g;
}

ImuModel::Reading ImuModel::sample(const Vector3d& w_true, const Vector3d& f_true) {
  const Vector3d w = w_true + gyro_bias_ + gyro_sigma_ * gaussian3();
  const Vector3d f = f_true + accel_bias_ + accel_sigma_ * gaussian3();
  if (spec_.dlpf_hz <= 0.0) return {w, f};
  if (!started_) {
    gyro_lp_.reset(w_true + gyro_bias_);
    accel_lp_.reset(f_true + accel_bias_);
    started_ = true;
  }
  return {gyro_lp_.step(w), accel_lp_.step(f)};
}

}  // namespace stewie::dynamics
