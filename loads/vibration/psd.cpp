// ASD tables and their synthesis: the only translation unit that includes FFTW.
#include "loads/vibration/psd.h"

#include <fftw3.h>
#include <fmt/format.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "geometry/units.h"

namespace stewie::loads {
namespace {
using units::kPi;

// The slope of a level change of `db` per octave, as a log-log exponent: 10^(db/10) = 2^b.
double db_per_octave(double db) { return db / 10.0 / std::log10(2.0); }
}  // namespace

Psd::Psd(std::vector<std::pair<double, double>> points, std::string name) : points_(std::move(points)), name_(std::move(name)) {
  if (points_.size() < 2) throw std::invalid_argument(name_ + ": an ASD needs at least two breakpoints");
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (!(points_[i].first > 0.0) || !(points_[i].second > 0.0)) {
      throw std::invalid_argument(fmt::format("{}: breakpoint {} must have a positive frequency and level", name_, i));
    }
    if (i > 0 && !(points_[i].first > points_[i - 1].first)) {
      throw std::invalid_argument(fmt::format("{}: breakpoint {} ({} Hz) does not come after {} Hz", name_, i,
                                              points_[i].first, points_[i - 1].first));
    }
  }
}

Psd Psd::gevs_qualification() {
  // GSFC-STD-7000A table 2.4-3: 20 Hz 0.026 g^2/Hz, +6 dB/oct to 50 Hz, 0.16 g^2/Hz to 800 Hz,
  // -6 dB/oct to 2000 Hz (where it is back at 0.026).
  const double s2000 = 0.16 * std::pow(2000.0 / 800.0, -db_per_octave(6.0));
  return Psd({{20.0, 0.026}, {50.0, 0.16}, {800.0, 0.16}, {2000.0, s2000}}, "gevs_qualification");
}

Psd Psd::gevs_acceptance() { return gevs_qualification().scaled(0.5, "gevs_acceptance"); }  // 3 dB lower

Psd Psd::gevs_workmanship() {
  // 0.01 g^2/Hz at 20 Hz, +3 dB/oct to 0.04 at 80 Hz, flat to 500 Hz, -3 dB/oct to 2000 Hz.
  return Psd({{20.0, 0.01}, {80.0, 0.04}, {500.0, 0.04}, {2000.0, 0.01}}, "gevs_workmanship");
}

Psd Psd::scaled(double factor, const std::string& name) const {
  std::vector<std::pair<double, double>> p = points_;
  for (auto& [f, s] : p) s *= factor;
  return Psd(std::move(p), name);
}

double Psd::at(double f) const {
  if (f < points_.front().first || f > points_.back().first) return 0.0;
  for (std::size_t i = 1; i < points_.size(); ++i) {
    if (f <= points_[i].first) {
      const auto& [f1, s1] = points_[i - 1];
      const auto& [f2, s2] = points_[i];
      const double b = std::log(s2 / s1) / std::log(f2 / f1);
      return s1 * std::pow(f / f1, b);
    }
  }
  return points_.back().second;
}

double Psd::grms() const {
  double ms = 0.0;
  for (std::size_t i = 1; i < points_.size(); ++i) {
    const auto& [f1, s1] = points_[i - 1];
    const auto& [f2, s2] = points_[i];
    const double b = std::log(s2 / s1) / std::log(f2 / f1);
    ms += std::abs(b + 1.0) < 1e-12 ? s1 * f1 * std::log(f2 / f1) : s1 * f1 / (b + 1.0) * (std::pow(f2 / f1, b + 1.0) - 1.0);
  }
  return std::sqrt(ms);
}

std::vector<double> synthesize(const Psd& psd, double sample_hz, int n, unsigned seed) {
  // x(t) = sum_k A_k cos(2 pi f_k t + phi_k), A_k = sqrt(2 S(f_k) df): its mean square is
  // sum S(f_k) df. FFTW's inverse real transform is unnormalised: a bin X_k = A_k / 2 e^(i phi).
  const int nc = n / 2 + 1;
  const double df = sample_hz / n;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
  fftw_complex* X = fftw_alloc_complex(nc);
  double* x = fftw_alloc_real(n);
  for (int k = 0; k < nc; ++k) {
    const double f = k * df;
    const double A = (k == 0 || (n % 2 == 0 && k == n / 2)) ? 0.0 : std::sqrt(2.0 * psd.at(f) * df);
    const double p = phase(rng);
    X[k][0] = 0.5 * A * std::cos(p);
    X[k][1] = 0.5 * A * std::sin(p);
  }
  const fftw_plan plan = fftw_plan_dft_c2r_1d(n, X, x, FFTW_ESTIMATE);
  fftw_execute(plan);
  std::vector<double> out(x, x + n);
  fftw_destroy_plan(plan);
  fftw_free(X);
  fftw_free(x);
  return out;
}

}  // namespace stewie::loads
