#include "studies/report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <unistd.h>

#include "geometry/units.h"
#include "studies/report_html.h"

namespace stewie::studies {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using units::Nm_to_kgcm;

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
// Infinite margins (nothing applied) have no JSON number: they are written as null.
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json quasi_static_json(const loads::CaseResult& r) {
  json c;
  c["name"] = r.input.name;
  c["type"] = "quasi_static";
  c["ok"] = r.ok;
  if (!r.ok) c["error"] = r.error;
  c["inputs"] = {{"load_factor_g", vec(r.input.gravity_B_mps2 / units::kStandardGravity_mps2)},
                 {"payload_kg", r.input.payload_kg},
                 {"plate_force_N", vec(r.input.plate_force_B_N)},
                 {"factor_of_safety", r.input.factor_of_safety}};
  if (r.ok) {
    c["pose"] = {{"servo_angles_rad", vec(r.config.servo_rad)},
                 {"plate_origin_m", vec(r.config.plate.p_BP_B)},
                 {"plate_rpy_rad", vec(r.plate_rpy_rad)},
                 {"elbow_angles_rad", vec(r.config.elbow_rad)}};
    json joints = json::array();
    for (const auto& j : r.joints) {
      json jj = {{"name", j.name},           {"kind", j.kind},
                 {"parent", j.parent},       {"child", j.child},
                 {"point_m", vec(j.p_BJ_B)}, {"force_N", vec(j.force_B_N)},
                 {"moment_Nm", vec(j.moment_B_Nm)}, {"force_magnitude_N", j.force_B_N.norm()}};
      if (j.kind == "revolute") jj["axis"] = vec(j.axis_B);
      joints.push_back(jj);
    }
    c["joints"] = joints;
    json servos = json::array();
    for (const auto& s : r.servos) {
      servos.push_back({{"name", s.name},
                        {"torque_Nm", s.torque_Nm},
                        {"stall_torque_Nm", s.stall_torque_Nm},
                        {"margin", number(s.margin)}});
    }
    c["servos"] = servos;
    c["capacity"] = {{"allowable_N", r.capacity.allowable_N},
                     {"applied_N", r.capacity.applied_N},
                     {"margin", number(r.capacity.margin)}};
    c["checks"] = {{"equilibrium_residual", r.checks.equilibrium_residual},
                   {"plate_free_reaction_N", r.checks.plate_free_reaction_N},
                   {"constraint_error_m", r.checks.constraint_error_m},
                   {"locked_conditioning", r.checks.locked_conditioning}};
  }
  c["pass"] = r.pass;
  return c;
}

json clearance_json(const loads::ClearanceSweepResult& r) {
  const auto& in = r.input;
  auto range = [](const loads::Range& x, double scale) { return json::array({x.min * scale, x.max * scale, x.steps}); };
  json c;
  c["name"] = in.name;
  c["type"] = "clearance_sweep";
  c["ok"] = r.ok;
  if (!r.ok) c["error"] = r.error;
  c["inputs"] = {{"roll_deg", range(in.roll_rad, units::rad_to_deg(1.0))},
                 {"pitch_deg", range(in.pitch_rad, units::rad_to_deg(1.0))},
                 {"heave_mm", range(in.heave_m, 1e3)},
                 {"min_clearance_mm", in.allowable_m * 1e3}};
  if (r.ok) {
    c["clearance"] = {{"min_clearance_m", r.min_clearance_m},
                      {"allowable_m", in.allowable_m},
                      {"pair", {r.part_a, r.part_b}},
                      {"point_m", vec(r.point_B)},
                      {"interference", r.interference},
                      {"poses_checked", r.poses_checked},
                      {"poses_unreachable", r.poses_unreachable},
                      {"pairs_checked", r.pairs},
                      {"sample_error_bound_m", loads::ClearanceChecker::kSampleSpacing_m / 2}};
    c["pose"] = {{"servo_angles_rad", vec(r.worst.servo_rad)},
                 {"plate_origin_m", vec(r.worst.plate.p_BP_B)},
                 {"plate_rpy_rad", vec(r.worst_rpy_rad)},
                 {"heave_m", r.worst_heave_m}};
  }
  c["pass"] = r.pass;
  return c;
}


void write_file(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
  f.close();
  if (!f) throw std::runtime_error(fmt::format("{}: cannot write the file", p.string()));
}
}  // namespace

SplitCases split_cases(const StudyReport& report) {
  SplitCases out;
  for (const auto& c : report.cases) {
    out.failed += outcome_pass(c) ? 0 : 1;
    if (const auto* q = std::get_if<loads::CaseResult>(&c)) out.quasi_static.push_back(q);
    else out.clearance.push_back(&std::get<loads::ClearanceSweepResult>(c));
  }
  return out;
}

const loads::ServoMargin& weakest_servo(const loads::CaseResult& c) {
  return *std::min_element(c.servos.begin(), c.servos.end(),
                           [](const auto& a, const auto& b) { return a.margin < b.margin; });
}

const dynamics::JointReaction& most_loaded_joint(const loads::CaseResult& c) {
  return *std::max_element(c.joints.begin(), c.joints.end(),
                           [](const auto& a, const auto& b) { return a.force_B_N.norm() < b.force_B_N.norm(); });
}

std::string format_margin(double m) { return std::isfinite(m) ? fmt::format("{:+.2f}", m) : "inf"; }

bool outcome_pass(const CaseOutcome& c) {
  return std::visit([](const auto& r) { return r.pass; }, c);
}

json report_json(const StudyReport& report) {
  json j;
  j["schema"] = "stewie-report/1";
  j["study"] = report.study.name;
  j["study_file"] = report.study.file;
  j["robot"] = {{"name", report.robot_name},
                {"file", report.study.robot_path},
                {"moving_mass_kg", report.moving_mass_kg},
                {"dof", report.topology.dof},
                {"gruebler_dof", report.topology.gruebler_dof}};
  json cases = json::array();
  int failed = 0;
  for (const auto& c : report.cases) {
    cases.push_back(std::visit([](const auto& r) {
      if constexpr (std::is_same_v<std::decay_t<decltype(r)>, loads::CaseResult>) return quasi_static_json(r);
      else return clearance_json(r);
    }, c));
    failed += outcome_pass(c) ? 0 : 1;
  }
  j["cases"] = cases;
  j["summary"] = {{"cases", report.cases.size()}, {"failed", failed}, {"pass", failed == 0}};
  return j;
}

std::string report_markdown(const StudyReport& report) {
  const SplitCases split = split_cases(report);
  const auto& qs = split.quasi_static;
  const auto& cl = split.clearance;
  const int failed = split.failed;
  std::string md;
  md += fmt::format("# Study `{}`: {}\n\n", report.study.name,
                    failed == 0 ? "PASS" : fmt::format("FAIL ({} of {} cases)", failed, report.cases.size()));
  if (!report.study.description.empty()) md += report.study.description + "\n\n";
  md += fmt::format(
      "Robot **{}** (`{}`): moving mass {:.1f} g, {} DoF (rank of the constraint Jacobian; "
      "Gruebler-Kutzbach gives {}).\n\n",
      report.robot_name, report.study.robot_path, units::kg_to_g(report.moving_mass_kg),
      report.topology.dof, report.topology.gruebler_dof);
  if (!qs.empty()) {
    md += "## Load cases\n\n";
    md += "Margin = allowable / (factor of safety x applied) - 1; a case passes when every margin "
          "is >= 0. Servo allowable is the stall torque; capacity allowable is the robot's rated "
          "load, against the resultant force the legs put on the plate.\n\n";
    md += "| case | load factor (g) | payload (kg) | worst joint | force (N) | max servo torque (N m / kg-cm) | "
          "servo margin | plate load (N) | capacity margin | result |\n";
    md += "|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto* cp : qs) {
      const auto& c = *cp;
      const Eigen::Vector3d n = c.input.gravity_B_mps2 / units::kStandardGravity_mps2;
      const std::string lf = fmt::format("[{:g}, {:g}, {:g}]", n.x(), n.y(), n.z());
      if (!c.ok) {
        md += fmt::format("| {} | {} | {:g} | | | | | | | **ERROR** |\n", c.input.name, lf, c.input.payload_kg);
        continue;
      }
      const dynamics::JointReaction* worst = &most_loaded_joint(c);
      const loads::ServoMargin* ws = &weakest_servo(c);
      md += fmt::format("| {} | {} | {:g} | {} | {:.2f} | {:.4f} / {:.3f} ({}) | {} | {:.2f} | {} | {} |\n",
                        c.input.name, lf, c.input.payload_kg, worst->name, worst->force_B_N.norm(),
                        ws->torque_Nm, Nm_to_kgcm(ws->torque_Nm), ws->name, format_margin(ws->margin),
                        c.capacity.applied_N, format_margin(c.capacity.margin), c.pass ? "pass" : "**FAIL**");
    }
    md += "\n";
  }
  if (!cl.empty()) {
    md += "## Clearance\n\n";
    md += fmt::format("Smallest distance between parts that should not touch, over each sweep's grid of reachable "
                      "poses (sampled to within {:.2f} mm).\n\n", loads::ClearanceChecker::kSampleSpacing_m / 2 * 1e3);
    md += "| case | poses (unreachable) | min clearance (mm) | between | at roll / pitch / heave | allowable (mm) | result |\n";
    md += "|---|---|---|---|---|---|---|\n";
    for (const auto* cp : cl) {
      const auto& c = *cp;
      if (!c.ok) {
        md += fmt::format("| {} | | | | | | **ERROR**: {} |\n", c.input.name, c.error);
        continue;
      }
      md += fmt::format("| {} | {} ({}) | {}{:.3f} | {} / {} | {:.2f} deg / {:.2f} deg / {:.2f} mm | {:.2f} | {} |\n",
                        c.input.name, c.poses_checked, c.poses_unreachable, c.interference ? "INTERFERENCE " : "",
                        c.min_clearance_m * 1e3, c.part_a, c.part_b, units::rad_to_deg(c.worst_rpy_rad[0]),
                        units::rad_to_deg(c.worst_rpy_rad[1]), c.worst_heave_m * 1e3, c.input.allowable_m * 1e3,
                        c.pass ? "pass" : "**FAIL**");
    }
    md += "\n";
  }
  for (const auto* cp : qs) {
    const auto& c = *cp;
    md += fmt::format("## {}\n\n", c.input.name);
    if (!c.ok) {
      md += fmt::format("**Error:** {}\n\n", c.error);
      continue;
    }
    md += fmt::format(
        "Servo angles [{:.2f}, {:.2f}, {:.2f}] deg; plate at [{:.2f}, {:.2f}, {:.2f}] mm, roll "
        "{:.2f} deg, pitch {:.2f} deg, yaw {:.3f} deg. Factor of safety {:g}.\n\n",
        units::rad_to_deg(c.config.servo_rad[0]), units::rad_to_deg(c.config.servo_rad[1]),
        units::rad_to_deg(c.config.servo_rad[2]), units::m_to_mm(c.config.plate.p_BP_B.x()),
        units::m_to_mm(c.config.plate.p_BP_B.y()), units::m_to_mm(c.config.plate.p_BP_B.z()),
        units::rad_to_deg(c.plate_rpy_rad[0]), units::rad_to_deg(c.plate_rpy_rad[1]),
        units::rad_to_deg(c.plate_rpy_rad[2]), c.input.factor_of_safety);
    md += "| joint | force [x, y, z] (N) | abs (N) | moment [x, y, z] (N m) |\n|---|---|---|---|\n";
    for (const auto& j : c.joints) {
      md += fmt::format("| {} | [{:.3f}, {:.3f}, {:.3f}] | {:.3f} | [{:.4f}, {:.4f}, {:.4f}] |\n", j.name,
                        j.force_B_N.x(), j.force_B_N.y(), j.force_B_N.z(), j.force_B_N.norm(),
                        j.moment_B_Nm.x(), j.moment_B_Nm.y(), j.moment_B_Nm.z());
    }
    md += "\n| servo | torque (N m) | torque (kg-cm) | stall (kg-cm) | margin |\n|---|---|---|---|---|\n";
    for (const auto& s : c.servos) {
      md += fmt::format("| {} | {:.4f} | {:.3f} | {:.2f} | {} |\n", s.name, s.torque_Nm,
                        Nm_to_kgcm(s.torque_Nm), Nm_to_kgcm(s.stall_torque_Nm), format_margin(s.margin));
    }
    md += fmt::format("\nPlate load {:.2f} N against {:.2f} N ({:.2f} kgf) rated: margin {}. "
                      "Equilibrium residual {:.1e}.\n\n",
                      c.capacity.applied_N, c.capacity.allowable_N,
                      units::N_to_kgf(c.capacity.allowable_N), format_margin(c.capacity.margin),
                      c.checks.equilibrium_residual);
  }
  return md;
}

std::string write_report(const StudyReport& report, const std::string& out_dir) {
  const fs::path final_dir = fs::path(out_dir) / report.study.name;
  const fs::path tmp_dir = fs::path(out_dir) / fmt::format(".{}.tmp-{}", report.study.name, getpid());
  std::error_code ec;
  fs::create_directories(tmp_dir, ec);
  if (ec) throw std::runtime_error(fmt::format("{}: cannot create the directory: {}", tmp_dir.string(), ec.message()));

  write_file(tmp_dir / "report.json", report_json(report).dump(2) + "\n");
  write_file(tmp_dir / "report.md", report_markdown(report));
  write_file(tmp_dir / "report.html", report_html(report));

  std::string joints = "case,joint,kind,parent,child,point_x_m,point_y_m,point_z_m,force_x_N,force_y_N,force_z_N,"
                       "force_magnitude_N,moment_x_Nm,moment_y_Nm,moment_z_Nm\n";
  std::string servos = "case,servo,torque_Nm,stall_torque_Nm,margin,pass\n";
  for (const auto& outcome : report.cases) {
    const auto* cp = std::get_if<loads::CaseResult>(&outcome);
    if (!cp) continue;  // clearance sweeps have no joints or servos
    const auto& c = *cp;
    for (const auto& j : c.joints) {
      joints += fmt::format("{},{},{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n",
                            c.input.name, j.name, j.kind, j.parent, j.child, j.p_BJ_B.x(), j.p_BJ_B.y(),
                            j.p_BJ_B.z(), j.force_B_N.x(), j.force_B_N.y(), j.force_B_N.z(),
                            j.force_B_N.norm(), j.moment_B_Nm.x(), j.moment_B_Nm.y(), j.moment_B_Nm.z());
    }
    for (const auto& s : c.servos) {
      servos += fmt::format("{},{},{:.9g},{:.9g},{},{}\n", c.input.name, s.name, s.torque_Nm,
                            s.stall_torque_Nm, std::isfinite(s.margin) ? fmt::format("{:.9g}", s.margin) : "inf",
                            s.margin >= 0 ? "true" : "false");
    }
  }
  write_file(tmp_dir / "joints.csv", joints);
  write_file(tmp_dir / "servos.csv", servos);

  // Swap the finished directory into place.
  fs::remove_all(final_dir, ec);
  fs::rename(tmp_dir, final_dir, ec);
  if (ec) throw std::runtime_error(fmt::format("{}: cannot move the report into place: {}", final_dir.string(), ec.message()));
  return final_dir.string();
}

}  // namespace stewie::studies
