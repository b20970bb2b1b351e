#include "studies/input/case_reading.h"

#include "geometry/input_file.h"

#include <Eigen/Eigenvalues>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <fstream>
#include <sstream>

#include "geometry/units.h"

namespace stewie::studies {
using units::deg_to_rad;

const MapSpec& pose_spec() {
  static const MapSpec m{"pose",
                         "A pose of the plate, {roll_deg, pitch_deg, heave_mm} or {servo_deg}; home when absent.",
                         {number("roll_deg", "deg", -90.0, 90.0, 0.0, "plate roll about the base x axis"),
                          number("pitch_deg", "deg", -90.0, 90.0, 0.0, "plate pitch about y"),
                          number("heave_mm", "mm", -1000.0, 1000.0, 0.0, "plate height from home"),
                          optional_key("servo_deg", "[a, b, c]", "deg", "", "the three crank angles instead (-180 to 180)")}};
  return m;
}

const MapSpec& payload_spec() {
  static const MapSpec m{"payload",
                         "A payload body on the plate (instead of payload_kg, a point mass at the plate point).",
                         {required_number("mass_kg", "kg", 0.0, 100.0, ""),
                          optional_key("com_mm", "[x, y, z]", "mm", "[0, 0, 0]", "centre of mass from the plate point, plate frame"),
                          optional_key("inertia_kgm2", "[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]", "kg m^2", "a point mass",
                                       "about the centre of mass")}};
  return m;
}

std::vector<KeySpec> payload_keys() {
  return {number("payload_kg", "kg", 0.0, 100.0, 0.0, "a point payload at the plate's reference point"),
          optional_key("payload", "mapping", "", "", "a payload body instead: see `payload`")};
}

KeySpec pose_key(const std::string& meaning) { return optional_key("pose", "mapping", "", "home", meaning + ": see `pose`"); }

KeySpec load_factor_key(bool required) {
  const std::string meaning = "apparent gravity in the base frame, in g (pad: [0, 0, -1]; within +-100)";
  return required ? optional_key("load_factor_g", "[x, y, z]", "g", "", meaning + "; this or rocket_accel_g is required")
                  : optional_key("load_factor_g", "[x, y, z]", "g", "[0, 0, -1]", meaning);
}

KeySpec rocket_accel_key() {
  return optional_key("rocket_accel_g", "number", "g", "",
                      "instead of load_factor_g: the rocket's acceleration along its axis (base +z), so the apparent load "
                      "is that plus 1 g: rocket_accel_g: 11 is load_factor_g: [0, 0, -12] (-100 to 100)");
}

Eigen::Vector3d read_apparent_gravity(const ConfigNode& c, bool required) {
  if (c.has("load_factor_g") && c.has("rocket_accel_g")) {
    c.fail_message("rocket_accel_g", "give either load_factor_g or rocket_accel_g, not both");
  }
  if (c.has("rocket_accel_g")) {
    const double a = c.number_in("rocket_accel_g", -100.0, 100.0);
    c.vec3("load_factor_g", Eigen::Vector3d::Zero());
    // The rocket accelerates at a g along +z; the apparent gravity is -(a + 1) g along z.
    return Eigen::Vector3d(0.0, 0.0, -(a + 1.0) * units::kStandardGravity_mps2);
  }
  c.number("rocket_accel_g", 0.0);
  if (!c.has("load_factor_g")) {
    if (required) c.fail_message("", "missing the load: give load_factor_g: [x, y, z] (in g) or rocket_accel_g: a");
    c.vec3("load_factor_g", Eigen::Vector3d::Zero());
    return Eigen::Vector3d(0.0, 0.0, -units::kStandardGravity_mps2);
  }
  return read_load_factor(c);
}

KeySpec factor_of_safety_key() {
  return number_computed("factor_of_safety", "", 1.0, 10.0, "the study's", "margins are allowable / (factor x applied) - 1");
}

MapSpec case_spec(const std::string& type, const std::string& intro, std::vector<KeySpec> keys) {
  MapSpec m{"cases[] (type: " + type + ")", intro, {}};
  m.keys.push_back(required_key("name", "string", "", "names the case and its files: letters, digits, '-', '_', '.'"));
  m.keys.push_back(required_key("type", "string", "", type));
  for (auto& k : keys) m.keys.push_back(std::move(k));
  return m;
}

loads::PoseSpec read_pose(const ConfigNode& c, const std::string& key) {
  loads::PoseSpec pose;
  if (!c.has(key)) return c.optional_map(key), pose;  // home
  const ConfigNode p = c.map(key);
  p.expect(pose_spec());
  if (p.has("servo_deg")) {
    if (p.has("roll_deg") || p.has("pitch_deg") || p.has("heave_mm")) {
      p.fail_message("", "give either servo_deg or {roll_deg, pitch_deg, heave_mm}, not both");
    }
    pose.kind = loads::PoseSpec::Kind::kServoAngles;
    const std::vector<double> s = p.numbers("servo_deg", 3);
    for (int i = 0; i < 3; ++i) {
      if (std::abs(s[i]) > 180.0) p.fail("servo_deg", "three angles from -180 to 180 degrees");
      pose.servo_rad[i] = deg_to_rad(s[i]);
    }
  } else {
    pose.kind = loads::PoseSpec::Kind::kTiltHeave;
    pose.roll_rad = deg_to_rad(p.schema_number("roll_deg"));
    pose.pitch_rad = deg_to_rad(p.schema_number("pitch_deg"));
    pose.heave_m = units::mm_to_m(p.schema_number("heave_mm"));
  }
  p.finish();
  return pose;
}

loads::Range read_range(const ConfigNode& c, const std::string& key, double lo, double hi, double to_si) {
  if (!c.has(key)) return c.number(key, 0.0), loads::Range{};
  const std::vector<double> v = c.numbers(key, 3);
  if (v[0] < lo || v[1] > hi || v[0] > v[1] || v[2] < 1 || v[2] > 200 || v[2] != std::floor(v[2])) {
    c.fail(key, fmt::format("[min, max, steps] with {} <= min <= max <= {} and 1 <= steps <= 200", lo, hi));
  }
  return loads::Range{v[0] * to_si, v[1] * to_si, static_cast<int>(v[2])};
}

Eigen::Vector3d read_load_factor(const ConfigNode& c, const std::string& key) {
  // Past 1000 g no quasi-static load is real: m/s^2 typed as g (16 g is 157 m/s^2). Past
  // 100 g it runs (a pyrotechnic shock's peak can), with a warning.
  const Eigen::Vector3d n_g = c.vec3(key);
  if (n_g.cwiseAbs().maxCoeff() > 1000.0) c.fail(key, "load factors within +-1000 g (in g, not m/s^2)");
  if (n_g.norm() > 100.0) {
    c.warn(key, fmt::format("a load factor of {:.4g} g: past 100 g, check it is in g and not m/s^2", n_g.norm()));
  }
  return n_g * units::kStandardGravity_mps2;
}

Eigen::Vector3d read_direction(const ConfigNode& c, const std::string& key) {
  const Eigen::Vector3d d = c.vec3(key);
  if (!(d.norm() > 1e-9)) c.fail(key, "a direction [x, y, z] that is not zero");
  return d.normalized();
}

std::vector<std::pair<double, double>> read_table(const ConfigNode& c, const std::string& key, const std::string& shape,
                                                  double lo, double hi) {
  std::vector<std::pair<double, double>> out;
  for (const auto& r : c.rows(key, 2)) {
    if (!(r[0] > 0.0) || (!out.empty() && !(r[0] > out.back().first)) || !(r[1] >= lo && r[1] <= hi)) {
      c.fail(key, fmt::format("{} with frequencies positive and increasing and values from {:g} to {:g}", shape, lo, hi));
    }
    out.push_back({r[0], r[1]});
  }
  return out;
}

dynamics::Payload read_payload(const ConfigNode& c) {
  if (c.has("payload_kg") && c.has("payload")) c.fail_message("payload", "give either payload_kg or payload, not both");
  if (!c.has("payload")) {
    c.optional_map("payload");
    return dynamics::Payload::point(c.schema_number("payload_kg"));
  }
  c.number("payload_kg", 0.0);
  const ConfigNode p = c.map("payload");
  p.expect(payload_spec());
  dynamics::Payload out = read_payload_shape(p);
  out.mass_kg = p.schema_number("mass_kg");
  p.finish();
  return out;
}

dynamics::Payload read_payload_shape(const ConfigNode& p) {
  dynamics::Payload out;
  const Eigen::Vector3d com_mm = p.vec3("com_mm", Eigen::Vector3d::Zero());
  out.p_PQ_P = units::mm_to_m(com_mm);
  if (out.p_PQ_P.cwiseAbs().maxCoeff() > 1.0) p.fail("com_mm", "a centre of mass within 1000 mm of the plate point");
  // A payload's centre of mass is millimetres to centimetres from the plate: under 1 mm, but
  // not at it, is metres typed in the mm key ([0, 0, 0.04] for 40 mm), which would put a tall
  // payload's lever arm 1000 times too short.
  if (const double largest = com_mm.cwiseAbs().maxCoeff(); largest > 0.0 && largest < 1.0) {
    p.fail_message("com_mm", fmt::format("[{:g}, {:g}, {:g}] mm is within 1 mm of the plate point: is it in metres? This "
                                         "key is in mm ([{:g}, {:g}, {:g}] m is written [{:g}, {:g}, {:g}])",
                                         com_mm.x(), com_mm.y(), com_mm.z(), com_mm.x(), com_mm.y(), com_mm.z(),
                                         units::m_to_mm(com_mm.x()), units::m_to_mm(com_mm.y()), units::m_to_mm(com_mm.z())));
  }
  if (p.has("inertia_kgm2")) {
    const std::vector<double> I = p.numbers("inertia_kgm2", 6);
    out.I_Q_P << I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2];
    // A physical inertia is positive semi-definite and its principal moments obey the
    // triangle inequality.
    const Eigen::Vector3d e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(out.I_Q_P).eigenvalues();
    const double tol = 1e-9 * std::max(1e-12, e.cwiseAbs().maxCoeff());
    if (e.minCoeff() < -tol || e[0] + e[1] < e[2] - tol) {
      p.fail("inertia_kgm2", fmt::format("a physical inertia [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (positive principal moments "
                                         "with each no more than the sum of the others; these have {:.3g}, {:.3g}, {:.3g})",
                                         e[0], e[1], e[2]));
    }
  } else {
    p.number("inertia_kgm2", 0.0);
  }
  return out;
}

}  // namespace stewie::studies
