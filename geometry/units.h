#pragma once
// The one place where the units users write (mm, deg, g, kgf, kg-cm) meet the SI units used
// everywhere inside stewie. Config readers and report writers convert here and nowhere else.

namespace stewie::units {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kStandardGravity_mps2 = 9.80665;  // ISO 80000-3 standard gravity

constexpr double mm_to_m(double mm) { return mm * 1e-3; }
constexpr double m_to_mm(double m) { return m * 1e3; }
constexpr double deg_to_rad(double deg) { return deg * (kPi / 180.0); }
constexpr double rad_to_deg(double rad) { return rad * (180.0 / kPi); }
constexpr double g_to_kg(double grams) { return grams * 1e-3; }
constexpr double kg_to_g(double kg) { return kg * 1e3; }
constexpr double kgf_to_N(double kgf) { return kgf * kStandardGravity_mps2; }
constexpr double N_to_kgf(double N) { return N / kStandardGravity_mps2; }
constexpr double kgcm_to_Nm(double kgcm) { return kgcm * kStandardGravity_mps2 * 1e-2; }
constexpr double Nm_to_kgcm(double Nm) { return Nm / (kStandardGravity_mps2 * 1e-2); }
constexpr double Pa_to_MPa(double Pa) { return Pa * 1e-6; }
/// Load factor in g (apparent gravity) to acceleration in m/s^2.
constexpr double gee_to_mps2(double gee) { return gee * kStandardGravity_mps2; }
constexpr double mps2_to_gee(double a) { return a / kStandardGravity_mps2; }

}  // namespace stewie::units
