#include "loads/vibration/vibration.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <memory>
#include <mutex>

#include "geometry/body.h"
#include "geometry/units.h"
#include "loads/vibration/flexible_plate.h"

namespace stewie::loads {
namespace {
using units::kTwoPi;
}

std::vector<Mode> solve_modes(const dynamics::LinearModel& m) {
  std::vector<Mode> out;
  if (m.n == 0) return out;
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(m.K, m.M);
  for (int i = 0; i < m.n; ++i) {
    Mode mode;
    const double lambda = es.eigenvalues()[i];
    mode.frequency_Hz = (lambda >= 0 ? 1.0 : -1.0) * std::sqrt(std::abs(lambda)) / kTwoPi;
    mode.phi = es.eigenvectors().col(i);  // phi' M phi = 1
    const double w = std::sqrt(std::abs(lambda));
    const double strain = mode.phi.dot(m.K * mode.phi);
    const double structural = strain > 0 ? mode.phi.dot(m.K_structure * mode.phi) / strain : 0.0;
    mode.damping_ratio = (w > 0 ? mode.phi.dot(m.C * mode.phi) / (2.0 * w) : 0.0) + m.structural_damping_ratio * structural;
    for (int k = 0; k < 6; ++k) {
      const double p = mode.phi.dot(m.Gamma.col(k));
      mode.effective_mass[k] = p * p;
    }
    out.push_back(mode);
  }
  return out;
}

Excitation Excitation::translation(const Eigen::Vector3d& d) {
  Excitation e;
  e.a.head<3>() = d.normalized();
  return e;
}

Eigen::VectorXcd frequency_response(const dynamics::LinearModel& m, const Excitation& e, double f) {
  const std::complex<double> i(0.0, 1.0);
  const double w = kTwoPi * f;
  const Eigen::MatrixXcd D = m.K.cast<std::complex<double>>() + (2.0 * i * m.structural_damping_ratio) * m.K_structure -
                             (w * w) * m.M.cast<std::complex<double>>() + (i * w) * m.C;
  const Eigen::VectorXcd rhs = -(m.Gamma * e.a).cast<std::complex<double>>();
  const Eigen::VectorXcd x = D.partialPivLu().solve(rhs);
  return (m.Yx.cast<std::complex<double>>() + (i * w) * m.Yv) * x + (m.Yb * e.a).cast<std::complex<double>>();
}

SizeEstimate estimate_frequency_grid(double f0, double f1, int per_decade, int series) {
  constexpr int kModesBound = 60;  // 20 bodies' worth of modes: more than a 3-RRS has
  SizeEstimate e;
  const double base = std::max(2.0, std::ceil(per_decade * std::log10(f1 / f0)) + 1);
  e.cases = base + 25.0 * kModesBound;
  e.grid = fmt::format("{:.0f} points over {:g}-{:g} Hz at {} a decade, and up to 25 around each mode", base, f0, f1, per_decade);
  e.seconds = e.cases / kFrequencyPointsPerSecond;
  e.rate = fmt::format("{:.3g} points/s, one core", kFrequencyPointsPerSecond);
  e.memory_bytes = e.cases * series * sizeof(double);
  return e;
}

std::vector<double> frequency_grid(double f0, double f1, int per_decade, const std::vector<Mode>& modes) {
  std::vector<double> f;
  const int n = std::max(2, static_cast<int>(std::ceil(per_decade * std::log10(f1 / f0))) + 1);
  for (int k = 0; k < n; ++k) f.push_back(f0 * std::pow(f1 / f0, static_cast<double>(k) / (n - 1)));
  for (const Mode& mode : modes) {
    if (!(mode.frequency_Hz > f0 && mode.frequency_Hz < f1)) continue;
    const double half = std::max(mode.damping_ratio, 1e-4) * mode.frequency_Hz;  // half-power half-width
    for (int k = -12; k <= 12; ++k) {
      const double fk = mode.frequency_Hz + k * half / 4.0;
      if (fk > f0 && fk < f1) f.push_back(fk);
    }
  }
  std::sort(f.begin(), f.end());
  f.erase(std::unique(f.begin(), f.end(), [](double a, double b) { return std::abs(a - b) < 1e-12 * b; }), f.end());
  return f;
}

}  // namespace stewie::loads

namespace stewie::loads {
namespace {

// The plate's reduction is the costly part (meshing, CalculiX): once per robot and options for
// the run's cases (the modal, sine and random cases of one robot share it).
const PlateDeformation& reduced_plate(const dynamics::Robot& robot) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<PlateDeformation>> cache;
  const dynamics::Structure& st = robot.structure;
  const geometry::MassProperties mp = geometry::body_mass_properties(robot.plate);
  const std::string key = fmt::format("{}|{}|{}|{}|{}|{}", robot.source_file, robot.name, st.plate_mesh_size_m,
                                      st.plate_modes, mp.mass_kg, mp.p_BoBcm_B.norm());
  const std::lock_guard<std::mutex> lock(mutex);
  auto& slot = cache[key];
  if (!slot) {
    PlateReductionOptions o;
    o.mesh_size_m = st.plate_mesh_size_m;
    o.modes = st.plate_modes;
    slot = std::make_unique<PlateDeformation>(reduce_plate(robot, o));
  }
  return *slot;
}

}  // namespace

dynamics::LinearModel linearize_case(const dynamics::Plant& plant, const VibrationBase& b) {
  const dynamics::KinematicsResult pose = resolve_pose(plant.kinematics(), b.pose);
  if (!pose.ok) {
    dynamics::LinearModel m;
    m.error = pose.error;
    return m;
  }
  dynamics::LinearModel rigid = dynamics::linearize(plant, pose.config.servo_rad, b.gravity_B_mps2, b.payload);
  const dynamics::Robot& robot = plant.robot();
  if (!rigid.ok || !robot.structure.plate_flexible) return rigid;
  try {
    return with_flexible_plate(rigid, robot, b.payload, reduced_plate(robot));
  } catch (const std::exception& e) {
    dynamics::LinearModel m;
    m.error = fmt::format("structure: plate: flexible: {}", e.what());
    return m;
  }
}

double peak_magnitude(const Eigen::Vector3d& y0, const Eigen::Vector3cd& y1) {
  auto at = [&](double p) { return (y0 + (y1 * std::complex<double>(std::cos(p), std::sin(p))).real()).norm(); };
  double best = 0.0, best_p = 0.0;
  for (int k = 0; k < 72; ++k) {
    const double p = k * kTwoPi / 72.0;
    if (at(p) > best) best = at(p), best_p = p;
  }
  // Golden-section refinement within the best sample's neighbourhood.
  double lo = best_p - kTwoPi / 72.0, hi = best_p + kTwoPi / 72.0;
  for (int it = 0; it < 40; ++it) {
    const double a = hi - 0.618 * (hi - lo), b = lo + 0.618 * (hi - lo);
    if (at(a) > at(b)) hi = b;
    else lo = a;
  }
  return std::max(best, at(0.5 * (lo + hi)));
}

}  // namespace stewie::loads
