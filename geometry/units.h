#pragma once
// The one place where the units users write (mm, deg, g, kgf, kg-cm, MPa, g/cm3, ms) meet the
// SI units used everywhere inside stewie. Config readers, report writers and messages convert
// here and nowhere else: pi, standard gravity and every unit factor are defined once, below.
// control/ is freestanding and keeps its own float constants (control/types.h).
//
// Each function is the one multiplication (or division) it names, so a call gives the same bits
// as the factor written out. The vector forms (any type with `* double`, e.g. Eigen) return the
// evaluated vector, never an expression that could outlive its operand.

#include <type_traits>

namespace stewie::units {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;  // exact: doubling rounds as pi does
inline constexpr double kStandardGravity_mps2 = 9.80665;  // ISO 80000-3 standard gravity

// Lengths, areas, volumes and their higher moments.
constexpr double mm_to_m(double mm) { return mm * 1e-3; }
constexpr double m_to_mm(double m) { return m * 1e3; }
constexpr double mm2_to_m2(double mm2) { return mm2 * 1e-6; }
constexpr double m2_to_mm2(double m2) { return m2 * 1e6; }
constexpr double mm3_to_m3(double mm3) { return mm3 * 1e-9; }
constexpr double m3_to_mm3(double m3) { return m3 * 1e9; }
constexpr double mm4_to_m4(double mm4) { return mm4 * 1e-12; }
constexpr double m4_to_mm4(double m4) { return m4 * 1e12; }
constexpr double m5_to_mm5(double m5) { return m5 * 1e15; }
constexpr double in_to_m(double in) { return in * 0.0254; }   // the international inch
constexpr double in_to_mm(double in) { return in * 25.4; }
constexpr double ft_to_m(double ft) { return ft * 0.3048; }   // the international foot

// Angles and rates.
constexpr double deg_to_rad(double deg) { return deg * (kPi / 180.0); }
constexpr double rad_to_deg(double rad) { return rad * (180.0 / kPi); }
constexpr double rev_to_rad(double rev) { return rev * kTwoPi; }
constexpr double rpm_to_radps(double rpm) { return rpm * (kTwoPi / 60.0); }

// Time.
constexpr double ms_to_s(double ms) { return ms * 1e-3; }
constexpr double s_to_ms(double s) { return s * 1e3; }
constexpr double s_to_us(double s) { return s * 1e6; }
constexpr double us_to_s(double us) { return us * 1e-6; }

// Mass, density, force, torque, stress.
constexpr double g_to_kg(double grams) { return grams * 1e-3; }
constexpr double kg_to_g(double kg) { return kg * 1e3; }
constexpr double gcm3_to_kgm3(double gcm3) { return gcm3 * 1e3; }
constexpr double kgf_to_N(double kgf) { return kgf * kStandardGravity_mps2; }
constexpr double N_to_kgf(double N) { return N / kStandardGravity_mps2; }
constexpr double kgcm_to_Nm(double kgcm) { return kgcm * kStandardGravity_mps2 * 1e-2; }
constexpr double Nm_to_kgcm(double Nm) { return Nm / (kStandardGravity_mps2 * 1e-2); }
constexpr double MPa_to_Pa(double MPa) { return MPa * 1e6; }
constexpr double Pa_to_MPa(double Pa) { return Pa * 1e-6; }
constexpr double GPa_to_Pa(double GPa) { return GPa * 1e9; }
constexpr double Pa_to_GPa(double Pa) { return Pa * 1e-9; }

// Accelerations: a load factor in g (apparent gravity) and its milli- and micro-g.
constexpr double gee_to_mps2(double gee) { return gee * kStandardGravity_mps2; }
constexpr double mps2_to_gee(double a) { return a / kStandardGravity_mps2; }
constexpr double mg_to_gee(double mg) { return mg * 1e-3; }
constexpr double gee_to_mg(double gee) { return gee * 1e3; }
constexpr double ug_to_gee(double ug) { return ug * 1e-6; }
constexpr double gee_to_ug(double gee) { return gee * 1e6; }

// Vector forms of the length conversions (positions, sizes, translations).
template <class V, class = std::enable_if_t<!std::is_arithmetic_v<V>>>
V mm_to_m(const V& mm) {
  return mm * 1e-3;
}
template <class V, class = std::enable_if_t<!std::is_arithmetic_v<V>>>
V m_to_mm(const V& m) {
  return m * 1e3;
}

}  // namespace stewie::units
