#pragma once
// The linear algebra of vibration on a LinearModel (dynamics/linear_model.h): modes, frequency
// responses to base excitation, and responses to a random base acceleration. The case types
// (modal.h, sine_sweep.h, random_vibration.h) are built on these.
//
// Damping: the servos' (and any viscous) damping C, plus hysteretic structural damping: the
// compliant members' stiffness K_s is taken as K_s (1 + 2 i zeta_s) in frequency responses, and
// adds zeta_s times a mode's share of its strain energy in K_s to its modal damping ratio.

#include <Eigen/Core>
#include <complex>
#include <vector>

#include "dynamics/linear_model.h"
#include "geometry/units.h"
#include "loads/analysis.h"

namespace stewie::loads {

struct Mode {
  double frequency_Hz = 0.0;  ///< undamped natural frequency
  double damping_ratio = 0.0;
  Eigen::VectorXd phi;        ///< mass-normalised, in the model's reduced coordinates
  std::array<double, 6> effective_mass = {0, 0, 0, 0, 0, 0};  ///< kg (x, y, z), kg m^2 (rx, ry, rz)
};

/// Every mode, lowest first. A negative stiffness eigenvalue (an unstable equilibrium) comes
/// back with a negative frequency (-sqrt(|lambda|) / 2 pi); the caller reports it.
std::vector<Mode> solve_modes(const dynamics::LinearModel& model);

/// A unit base excitation: a translation direction (unit, B) or a rotation axis.
struct Excitation {
  Eigen::Matrix<double, 6, 1> a = Eigen::Matrix<double, 6, 1>::Zero();  ///< per unit input
  static Excitation translation(const Eigen::Vector3d& direction_B);
};

/// Every output's complex amplitude per unit base acceleration (m/s^2) at frequency f.
Eigen::VectorXcd frequency_response(const dynamics::LinearModel& model, const Excitation& e, double f_Hz);

/// Frequency points a second that the sine and random cases solve on the reference robot, its
/// linearisation included: 5,724 points in 1.31 s (sine) and 10,507 in 1.48 s (random),
/// measured with `stewie run` while other builds shared the machine; rounded down.
inline constexpr double kFrequencyPointsPerSecond = 4000.0;

/// The cost of a frequency grid before it is made: its points (as frequency_grid() makes
/// them, at most 25 more per mode in the range, taken as `modes_bound` modes), the time at
/// kFrequencyPointsPerSecond and the memory of `series` values per point.
SizeEstimate estimate_frequency_grid(double f0_Hz, double f1_Hz, int per_decade, int series);

/// A frequency grid from f0 to f1: `per_decade` points per decade, with extra points around
/// every mode in the range (+-3 half-power bandwidths) so no resonance is missed.
std::vector<double> frequency_grid(double f0_Hz, double f1_Hz, int per_decade, const std::vector<Mode>& modes);

}  // namespace stewie::loads

#include "loads/statics/quasi_static.h"

namespace stewie::loads {

/// What every vibration case linearises about: a load factor, a payload and a commanded pose.
struct VibrationBase {
  Eigen::Vector3d gravity_B_mps2 = Eigen::Vector3d(0, 0, -units::kStandardGravity_mps2);
  dynamics::Payload payload;
  PoseSpec pose;
  double factor_of_safety = 1.5;
};

/// The pose's servo angles as commands, then the linear model; or the reason there is none.
dynamics::LinearModel linearize_case(const dynamics::Plant& plant, const VibrationBase& b);

/// The static value plus the worst phase of a dynamic amplitude, for a vector quantity:
/// max over phase of |y0 + Re(y1 e^(i phase))| (sampled every 5 deg, then refined).
double peak_magnitude(const Eigen::Vector3d& y0, const Eigen::Vector3cd& y1);

}  // namespace stewie::loads
