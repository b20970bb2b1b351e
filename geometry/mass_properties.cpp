#include "geometry/mass_properties.h"

namespace stewie::geometry {
namespace {
// Shift term of the parallel-axis theorem: m (|c|^2 1 - c c^T).
Eigen::Matrix3d steiner(double m, const Eigen::Vector3d& c) {
  return m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
}
}  // namespace

MassProperties reexpress(const MassProperties& mp_B, const Eigen::Isometry3d& X_AB) {
  const Eigen::Matrix3d R_AB = X_AB.linear();
  MassProperties mp_A;
  mp_A.mass_kg = mp_B.mass_kg;
  mp_A.p_BoBcm_B = X_AB * mp_B.p_BoBcm_B;
  mp_A.I_Bcm_B = R_AB * mp_B.I_Bcm_B * R_AB.transpose();
  return mp_A;
}

MassProperties combine(const std::vector<MassProperties>& parts) {
  MassProperties total;
  for (const auto& p : parts) {
    total.mass_kg += p.mass_kg;
    total.p_BoBcm_B += p.mass_kg * p.p_BoBcm_B;
  }
  if (total.mass_kg <= 0.0) return MassProperties{};
  total.p_BoBcm_B /= total.mass_kg;
  for (const auto& p : parts) {
    total.I_Bcm_B += p.I_Bcm_B + steiner(p.mass_kg, p.p_BoBcm_B - total.p_BoBcm_B);
  }
  return total;
}

Eigen::Matrix3d inertia_about_origin(const MassProperties& mp) {
  return mp.I_Bcm_B + steiner(mp.mass_kg, mp.p_BoBcm_B);
}

MassProperties scaled(const MassProperties& mp, double factor) {
  MassProperties s = mp;
  s.mass_kg *= factor;
  s.I_Bcm_B *= factor;
  return s;
}

}  // namespace stewie::geometry
