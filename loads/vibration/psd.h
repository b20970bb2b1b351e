#pragma once
// Acceleration spectral densities: the built-in GEVS levels (GSFC-STD-7000A, generic component
// random vibration), tables in log-log segments, their exact RMS, and the synthesis of a time
// series with the same spectrum (FFTW).

#include <string>
#include <utility>
#include <vector>

namespace stewie::loads {

/// An ASD as breakpoints (frequency Hz, g^2/Hz), straight lines on log-log axes between them,
/// zero outside.
class Psd {
 public:
  Psd() = default;
  /// Throws std::invalid_argument unless frequencies increase and values are positive.
  Psd(std::vector<std::pair<double, double>> points, std::string name);

  /// GEVS qualification (14.1 Grms), acceptance (3 dB lower: 10.0 Grms) and workmanship (6.8 Grms).
  static Psd gevs_qualification();
  static Psd gevs_acceptance();
  static Psd gevs_workmanship();

  double at(double f_Hz) const;  ///< g^2/Hz
  /// The exact integral over the table (each log-log segment in closed form): the RMS in g.
  double grms() const;
  double f_min() const { return points_.front().first; }
  double f_max() const { return points_.back().first; }
  const std::vector<std::pair<double, double>>& points() const { return points_; }
  const std::string& name() const { return name_; }
  /// The same spectrum scaled by `factor` (in g^2/Hz).
  Psd scaled(double factor, const std::string& name) const;

 private:
  std::vector<std::pair<double, double>> points_;
  std::string name_;
};

/// A base-acceleration time series (g) with this ASD: n samples at `sample_hz`, each frequency
/// bin's amplitude from the ASD and its phase random (a fixed seed gives the same series).
/// The series' mean square equals the ASD's integral over the bins to round-off.
std::vector<double> synthesize(const Psd& psd, double sample_hz, int n, unsigned seed);

}  // namespace stewie::loads
