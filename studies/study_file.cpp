#include "studies/study_file.h"

#include <filesystem>
#include <fmt/format.h>
#include <cmath>
#include <set>

#include "geometry/units.h"
#include "studies/config.h"
#include "studies/robot_file.h"

namespace stewie::studies {
namespace {
using units::deg_to_rad;

loads::PoseSpec read_pose(const ConfigNode& c) {
  loads::PoseSpec pose;
  if (!c.has("pose")) return pose;  // home
  const ConfigNode p = c.map("pose");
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
    pose.roll_rad = deg_to_rad(p.number_in("roll_deg", -90.0, 90.0, 0.0));
    pose.pitch_rad = deg_to_rad(p.number_in("pitch_deg", -90.0, 90.0, 0.0));
    pose.heave_m = units::mm_to_m(p.number_in("heave_mm", -1000.0, 1000.0, 0.0));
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

loads::QuasiStaticCase read_quasi_static(const ConfigNode& c, const std::string& name, double default_fos) {
  loads::QuasiStaticCase qs;
  qs.name = name;
  // Load factors beyond 100 g are almost certainly a units mistake (m/s^2 typed as g).
  const Eigen::Vector3d n_g = c.vec3("load_factor_g");
  if (n_g.cwiseAbs().maxCoeff() > 100.0) c.fail("load_factor_g", "load factors within +-100 g");
  qs.gravity_B_mps2 = n_g * units::kStandardGravity_mps2;
  qs.payload_kg = c.number_in("payload_kg", 0.0, 100.0, 0.0);
  qs.plate_force_B_N = c.vec3("plate_force_N", Eigen::Vector3d::Zero());
  if (qs.plate_force_B_N.cwiseAbs().maxCoeff() > 1e5) c.fail("plate_force_N", "forces within +-1e5 N");
  qs.pose = read_pose(c);
  qs.factor_of_safety = c.number_in("factor_of_safety", 1.0, 10.0, default_fos);
  return qs;
}

loads::ClearanceSweepCase read_clearance_sweep(const ConfigNode& c, const std::string& name) {
  loads::ClearanceSweepCase cs;
  cs.name = name;
  cs.roll_rad = read_range(c, "roll_deg", -90.0, 90.0, units::deg_to_rad(1.0));
  cs.pitch_rad = read_range(c, "pitch_deg", -90.0, 90.0, units::deg_to_rad(1.0));
  cs.heave_m = read_range(c, "heave_mm", -1000.0, 1000.0, 1e-3);
  cs.allowable_m = units::mm_to_m(c.number_in("min_clearance_mm", 0.0, 1000.0, 0.0));
  return cs;
}
}  // namespace

const std::string& case_name(const CaseSpec& c) {
  return std::visit([](const auto& x) -> const std::string& { return x.name; }, c);
}

Study load_study(const std::string& path) {
  const ConfigNode root = ConfigNode::load_file(path);
  Study study;
  study.file = path;
  study.name = root.string("study", std::filesystem::path(path).stem().string());
  study.description = root.string("description", "");
  const std::string dir = std::filesystem::path(path).parent_path().string();
  study.robot_path = resolve_robot(root.string("robot"), dir.empty() ? "." : dir);
  const double default_fos = root.number_in("factor_of_safety", 1.0, 10.0, kDefaultFactorOfSafety);

  std::set<std::string> names;
  for (const ConfigNode& c : root.list("cases")) {
    const std::string name = c.string("name");
    if (!names.insert(name).second) c.fail("name", "a case name not used before in this study");
    const std::string type = c.choice("type", {"quasi_static", "clearance_sweep"});
    if (type == "quasi_static") study.cases.push_back(read_quasi_static(c, name, default_fos));
    else study.cases.push_back(read_clearance_sweep(c, name));
    c.finish();
  }
  root.finish();
  return study;
}

}  // namespace stewie::studies
