// type: quasi_static: reading the case, and its sections of every report.
#include <array>
#include <fmt/format.h>

#include "geometry/units.h"
#include "studies/cases/case_kind.h"
#include "studies/input/case_reading.h"
#include "studies/cases/kinds.h"
#include "studies/report/report_format.h"
#include "studies/report/robot_svg.h"
#include "studies/report/svg_plot.h"

namespace stewie::studies {
namespace {
// A link's largest axial force (N), bending moment (N m) and torsion (N m) over its sections.
std::array<double, 3> section_peaks(const loads::LinkResult& L) {
  std::array<double, 3> p{0, 0, 0};
  for (const auto& x : L.sections) {
    p[0] = std::max(p[0], std::abs(x.axial_N));
    p[1] = std::max(p[1], std::hypot(x.bending_Nm[0], x.bending_Nm[1]));
    p[2] = std::max(p[2], std::abs(x.torsion_Nm));
  }
  return p;
}

using loads::QuasiStaticOutcome;
using nlohmann::json;
using units::Nm_to_kgcm;
using units::rad_to_deg;

const QuasiStaticOutcome& as_qs(const loads::Outcome& o) { return static_cast<const QuasiStaticOutcome&>(o); }

constexpr const char* kNoRatedCapacity =
    "no rated capacity: the robot file declares none (capacity or capacity_kgf), so there is no capacity check; "
    "applied_N is the plate load along its normal, model_limited_N what the model itself supports";

// The capacity margin for a table: "none" when the robot has no rating.
std::string md_capacity_margin(const loads::Capacity& cap) { return cap.rated ? md_margin(cap.margin) : "none"; }
std::string html_capacity_margin(const loads::Capacity& cap) { return cap.rated ? html_margin(cap.margin) : "none"; }

std::string load_factor(const QuasiStaticOutcome& c) {
  return format_vec(c.input.gravity_B_mps2 / units::kStandardGravity_mps2);
}

json pose_json(const dynamics::Configuration& config, const Eigen::Vector3d& rpy) {
  return {{"servo_angles_rad", json_vec(config.servo_rad)},
          {"plate_origin_m", json_vec(config.plate.p_BP_B)},
          {"plate_rpy_rad", json_vec(rpy)},
          {"elbow_angles_rad", json_vec(config.elbow_rad)}};
}

std::string pose_text(const QuasiStaticOutcome& c) {
  return fmt::format(
      "servo angles [{:.2f}, {:.2f}, {:.2f}] deg; plate at [{:.2f}, {:.2f}, {:.2f}] mm, roll {:.2f} deg, pitch {:.2f} "
      "deg, yaw {:.3f} deg",
      rad_to_deg(c.config.servo_rad[0]), rad_to_deg(c.config.servo_rad[1]), rad_to_deg(c.config.servo_rad[2]),
      units::m_to_mm(c.config.plate.p_BP_B.x()), units::m_to_mm(c.config.plate.p_BP_B.y()),
      units::m_to_mm(c.config.plate.p_BP_B.z()), rad_to_deg(c.plate_rpy_rad[0]), rad_to_deg(c.plate_rpy_rad[1]),
      rad_to_deg(c.plate_rpy_rad[2]));
}

std::string compliant_text(const QuasiStaticOutcome& c) {
  if (!c.compliant) return "";
  const loads::CompliantResult& r = *c.compliant;
  if (!r.equilibrium) {
    return "No compliant equilibrium: " + r.reason +
           (r.back_driven_rest ? fmt::format(" (the plate drops {:.2f} mm)", units::m_to_mm(r.sag_m)) : "") +
           ". The torques below are what the rigid statics needs at the commanded pose.";
  }
  return fmt::format("Compliant equilibrium ({} Newton iterations): the plate sags {:.3f} mm and tilts {:.3f} deg from the "
                     "commanded pose.",
                     r.iterations, units::m_to_mm(r.sag_m), rad_to_deg(r.tilt_change_rad));
}

class QuasiStaticKind final : public CaseKind {
 public:
  const char* type() const override { return loads::QuasiStaticAnalysis::kType; }

  std::vector<const MapSpec*> schema() const override {
    static const MapSpec m = case_spec(loads::QuasiStaticAnalysis::kType,
        "A steady load: joint reactions, servo torques and margins, the capacity check; with compliant: true, also the sag "
        "on the servos.",
        [] {
          std::vector<KeySpec> k = {load_factor_key(true), rocket_accel_key()};
          for (auto& p : payload_keys()) k.push_back(p);
          k.push_back(optional_key("plate_force_N", "[x, y, z]", "N", "[0, 0, 0]", "an extra force at the plate point, base frame"));
          k.push_back(pose_key("the commanded pose"));
          k.push_back(factor_of_safety_key());
          k.push_back(number_computed("yield_factor", "", 1.0, 10.0, "the study's", "factor on yield for links, shaft and joints"));
          k.push_back(number_computed("ultimate_factor", "", 1.0, 10.0, "the study's", "factor on ultimate for links, shaft and joints"));
          k.push_back(optional_key("compliant", "true | false", "", "false", "solve the equilibrium on the servos' stiffness too"));
          return k;
        }());
    return {&m, &pose_spec(), &payload_spec()};
  }

  std::unique_ptr<loads::Analysis> read(const ConfigNode& c, const std::string& name, const CaseDefaults& d) const override {
    loads::QuasiStaticCase qs;
    qs.name = name;
    qs.gravity_B_mps2 = read_apparent_gravity(c, true);
    qs.payload = read_payload(c);
    qs.plate_force_B_N = c.vec3("plate_force_N", Eigen::Vector3d::Zero());
    if (qs.plate_force_B_N.cwiseAbs().maxCoeff() > 1e5) c.fail("plate_force_N", "forces within +-1e5 N");
    qs.pose = read_pose(c);
    qs.factor_of_safety = c.schema_number("factor_of_safety", d.factor_of_safety);
    qs.strength.yield = c.schema_number("yield_factor", d.yield_factor);
    qs.strength.ultimate = c.schema_number("ultimate_factor", d.ultimate_factor);
    qs.compliant = c.boolean("compliant", false);
    return std::make_unique<loads::QuasiStaticAnalysis>(qs);
  }

  json to_json(const loads::Outcome& o) const override {
    const QuasiStaticOutcome& r = as_qs(o);
    json c;
    const dynamics::Payload& p = r.input.payload;
    c["inputs"] = {{"load_factor_g", json_vec(r.input.gravity_B_mps2 / units::kStandardGravity_mps2)},
                   {"payload_kg", p.mass_kg},
                   {"payload", {{"mass_kg", p.mass_kg},
                                {"com_m", json_vec(p.p_PQ_P)},
                                {"inertia_kgm2", {p.I_Q_P(0, 0), p.I_Q_P(1, 1), p.I_Q_P(2, 2), p.I_Q_P(0, 1), p.I_Q_P(0, 2), p.I_Q_P(1, 2)}}}},
                   {"plate_force_N", json_vec(r.input.plate_force_B_N)},
                   {"factor_of_safety", r.input.factor_of_safety},
                   {"compliant", r.input.compliant}};
    if (!r.ok()) return c;
    c["pose"] = pose_json(r.config, r.plate_rpy_rad);
    json joints = json::array();
    for (const auto& j : r.joints) {
      json jj = {{"name", j.name()},         {"kind", j.kind()},
                 {"parent", j.parent()},     {"child", j.child()},
                 {"point_m", json_vec(j.p_BJ_B)}, {"force_N", json_vec(j.force_B_N)},
                 {"moment_Nm", json_vec(j.moment_B_Nm)}, {"force_magnitude_N", j.force_B_N.norm()}};
      if (dynamics::joint_type(j.id) != dynamics::JointType::kBall) jj["axis"] = json_vec(j.axis_B);
      joints.push_back(jj);
    }
    c["joints"] = joints;
    json servos = json::array();
    for (const auto& s : r.servos) {
      json sj = {{"name", s.name},
                 {"torque_Nm", s.torque_Nm},
                 {"stall_torque_Nm", s.stall_torque_Nm},
                 {"margin", json_number(s.margin)},
                 {"gear_torque_Nm", s.gear_torque_Nm},
                 {"gear_strength_Nm", s.gear_strength_Nm},
                 {"gear_margin", json_number(s.gear_margin)}};
      if (std::isfinite(s.deflection_rad)) sj["deflection_rad"] = s.deflection_rad;
      servos.push_back(sj);
    }
    c["servos"] = servos;
    json links = json::array();
    for (const loads::LinkResult& L : r.links) {
      json sections = json::array();
      for (const loads::LinkSection& x : L.sections) {
        json sj = {{"s_m", x.s_m}, {"axial_N", x.axial_N}, {"shear_N", {x.shear_N[0], x.shear_N[1]}}, {"torsion_Nm", x.torsion_Nm},
                   {"bending_Nm", {x.bending_Nm[0], x.bending_Nm[1]}}};
        sj["von_mises_Pa"] = L.has_section ? json(x.von_mises_Pa) : json(nullptr);
        sections.push_back(sj);
      }
      json lj = {{"name", L.name}, {"length_m", L.length_m}, {"sections", sections}};
      if (L.has_section) {
        lj["max_von_mises_Pa"] = L.max_von_mises_Pa;
        lj["yield_Pa"] = L.yield_Pa;
        lj["ultimate_Pa"] = L.ultimate_Pa;
        lj["margin_yield"] = json_number(L.margin_yield);
        lj["margin_ultimate"] = json_number(L.margin_ultimate);
      } else {
        lj["max_von_mises_Pa"] = nullptr;
        lj["why_no_stress"] = "no beam section for this link in the robot file (bodies.<link>.section)";
      }
      if (L.buckling) {
        lj["buckling"] = {{"critical_N", L.buckling->critical_N}, {"compression_N", L.buckling->compression_N},
                          {"margin", json_number(L.buckling->margin)}, {"formula", L.buckling->formula},
                          {"slenderness", L.buckling->slenderness},
                          {"transition_slenderness", L.buckling->transition_slenderness}};
      }
      links.push_back(lj);
    }
    c["links"] = links;
    json shafts = json::array();
    for (const loads::ShaftResult& sh : r.servo_shafts) {
      shafts.push_back({{"name", sh.name}, {"bending_Nm", sh.bending_Nm}, {"torsion_Nm", sh.torsion_Nm},
                        {"von_mises_Pa", sh.von_mises_Pa}, {"margin_yield", json_number(sh.margin_yield)},
                        {"margin_ultimate", json_number(sh.margin_ultimate)}});
    }
    c["servo_shafts"] = shafts;
    json jchecks = json::array();
    for (const loads::JointCheck& jc : r.joint_checks) {
      jchecks.push_back({{"name", jc.name}, {"check", jc.check}, {"applied_N", jc.applied_N}, {"allowable_N", jc.allowable_N},
                         {"margin", json_number(jc.margin)}});
    }
    c["joint_checks"] = jchecks;
    c["strength_factors"] = {{"yield", r.input.strength.yield}, {"ultimate", r.input.strength.ultimate}};
    // A robot without a rating: no basis, allowable or margin (null, never 0), and a note.
    const loads::Capacity& cap = r.capacity;
    c["capacity"] = {{"rated", cap.rated},
                     {"basis", cap.rated ? json(cap.basis) : json(nullptr)},
                     {"includes_factor_of_safety", cap.rated ? json(cap.includes_factor_of_safety) : json(nullptr)},
                     {"allowable_N", cap.rated ? json(cap.allowable_N) : json(nullptr)},
                     {"applied_N", cap.applied_N},
                     {"applied_where", cap.applied_where},
                     {"lateral_N", cap.lateral_N},
                     {"margin", cap.rated ? json_number(cap.margin) : json(nullptr)},
                     {"model_limited_N", json_number(cap.model_limited_N)},
                     {"limiting", cap.limiting}};
    if (!cap.rated) c["capacity"]["note"] = kNoRatedCapacity;
    c["checks"] = {{"equilibrium_residual", r.checks.equilibrium_residual},
                   {"plate_free_reaction_N", r.checks.plate_free_reaction_N},
                   {"constraint_error_m", r.checks.constraint_error_m},
                   {"locked_conditioning", r.checks.locked_conditioning}};
    if (r.compliant) {
      const loads::CompliantResult& cr = *r.compliant;
      c["compliant"] = {{"equilibrium", cr.equilibrium},
                        {"commanded_pose", pose_json(cr.commanded, dynamics::rpy_from_rotation(cr.commanded.plate.R_BP))},
                        {"iterations", cr.iterations}};
      if (cr.equilibrium) {
        c["compliant"]["sag_m"] = cr.sag_m;
        c["compliant"]["tilt_change_rad"] = cr.tilt_change_rad;
        c["checks"]["compliant_residual_Nm"] = r.checks.compliant_residual_Nm;
      } else {
        c["compliant"]["reason"] = cr.reason;
        if (cr.back_driven_rest) {
          c["compliant"]["back_driven_rest"] = {{"servo_angles_rad", json_vec(cr.back_driven_rest->servo_rad)},
                                                {"plate_origin_m", json_vec(cr.back_driven_rest->plate.p_BP_B)},
                                                {"sag_m", cr.sag_m}};
        }
      }
    }
    return c;
  }

  std::string markdown_summary(const std::vector<const loads::Outcome*>& cases) const override {
    std::string md = "## Load cases\n\n";
    md += "Margin = allowable / (factor of safety x applied) - 1; a case passes when every margin is >= 0. Servo "
          "allowable is the stall torque; capacity allowable is the robot's rated load, against the resultant force the "
          "legs put on the plate.\n\n";
    md += "| case | load factor (g) | payload (kg) | worst joint | force (N) | max servo torque (N m / kg-cm) | "
          "servo margin | plate load (N) | capacity margin | result |\n";
    md += "|---|---|---|---|---|---|---|---|---|---|\n";
    for (const loads::Outcome* o : cases) {
      const QuasiStaticOutcome& c = as_qs(*o);
      if (!c.ok()) {
        md += fmt::format("| {} | {} | {:g} | | | | | | | **ERROR** |\n", c.name, load_factor(c), c.input.payload.mass_kg);
        continue;
      }
      const dynamics::JointReaction& worst = c.most_loaded_joint();
      const loads::ServoMargin& ws = c.weakest_servo();
      md += fmt::format("| {} | {} | {:g} | {} | {:.2f} | {:.4f} / {:.3f} ({}) | {} | {:.2f} | {} | {} |\n", c.name,
                        load_factor(c), c.input.payload.mass_kg, worst.name(), worst.force_B_N.norm(), ws.torque_Nm,
                        Nm_to_kgcm(ws.torque_Nm), ws.name, md_margin(ws.margin), c.capacity.applied_N,
                        md_capacity_margin(c.capacity), c.pass() ? "pass" : "**FAIL**");
    }
    return md + "\n";
  }

  std::string markdown_section(const loads::Outcome& o) const override {
    const QuasiStaticOutcome& c = as_qs(o);
    std::string md = fmt::format("## {}\n\n", c.name);
    if (!c.ok()) return md + fmt::format("**Error:** {}\n\n", c.error);
    md += fmt::format("{}. Factor of safety {:g}.\n\n", pose_text(c), c.input.factor_of_safety);
    if (c.compliant) md += compliant_text(c) + "\n\n";
    md += "| joint | force [x, y, z] (N) | abs (N) | moment [x, y, z] (N m) |\n|---|---|---|---|\n";
    for (const auto& j : c.joints) {
      md += fmt::format("| {} | [{:.3f}, {:.3f}, {:.3f}] | {:.3f} | [{:.4f}, {:.4f}, {:.4f}] |\n", j.name(), j.force_B_N.x(),
                        j.force_B_N.y(), j.force_B_N.z(), j.force_B_N.norm(), j.moment_B_Nm.x(), j.moment_B_Nm.y(),
                        j.moment_B_Nm.z());
    }
    md += "\n| servo | torque (N m) | torque (kg-cm) | stall (kg-cm) | margin | gear torque (N m) | gear strength (N m) | "
          "gear margin |";
    md += c.compliant && c.compliant->equilibrium ? " deflection (deg) |\n|---|---|---|---|---|---|---|---|---|\n"
                                                  : "\n|---|---|---|---|---|---|---|---|\n";
    for (const auto& s : c.servos) {
      md += fmt::format("| {} | {:.4f} | {:.3f} | {:.2f} | {} | {:.4f} | {:.3f} | {} |", s.name, s.torque_Nm,
                        Nm_to_kgcm(s.torque_Nm), Nm_to_kgcm(s.stall_torque_Nm), md_margin(s.margin), s.gear_torque_Nm,
                        s.gear_strength_Nm, md_margin(s.gear_margin));
      md += std::isfinite(s.deflection_rad) ? fmt::format(" {:+.3f} |\n", rad_to_deg(s.deflection_rad)) : "\n";
    }
    // The same tables as report.html: links, servo shafts, joint checks.
    if (!c.links.empty()) {
      md += "\n| link | max axial (N) | max bending (N m) | max torsion (N m) | max von Mises (MPa) | yield margin | ultimate "
            "margin | buckling margin |\n|---|---|---|---|---|---|---|---|\n";
      for (const loads::LinkResult& L : c.links) {
        const auto [n, b, t] = section_peaks(L);
        md += fmt::format("| {} | {:.2f} | {:.4f} | {:.4f} | {} | {} | {} | {} |\n", L.name, n, b, t,
                          L.has_section ? fmt::format("{:.2f}", L.max_von_mises_Pa * 1e-6) : "-",
                          L.has_section ? md_margin(L.margin_yield) : "-", L.has_section ? md_margin(L.margin_ultimate) : "-",
                          L.buckling ? md_margin(L.buckling->margin) : "-");
      }
    }
    if (!c.servo_shafts.empty()) {
      md += "\n| servo shaft | bending (N m) | torsion (N m) | von Mises (MPa) | yield margin | ultimate margin |\n"
            "|---|---|---|---|---|---|\n";
      for (const auto& sh : c.servo_shafts) {
        md += fmt::format("| {} | {:.4f} | {:.4f} | {:.2f} | {} | {} |\n", sh.name, sh.bending_Nm, sh.torsion_Nm,
                          sh.von_mises_Pa * 1e-6, md_margin(sh.margin_yield), md_margin(sh.margin_ultimate));
      }
    }
    if (!c.joint_checks.empty()) {
      md += "\n| joint | check | applied (N) | allowable (N) | margin |\n|---|---|---|---|---|\n";
      for (const auto& jc : c.joint_checks) {
        md += fmt::format("| {} | {} | {:.2f} | {:.0f} | {} |\n", jc.name, jc.check, jc.applied_N, jc.allowable_N,
                          md_margin(jc.margin));
      }
    }
    if (c.capacity.rated) {
      md += fmt::format("\nRated capacity ({}{}): {:.2f} N applied ({}) against {:.2f} N ({:.2f} kgf): margin {}.",
                        c.capacity.basis, c.capacity.includes_factor_of_safety ? ", factor of safety included" : "",
                        c.capacity.applied_N, c.capacity.applied_where, c.capacity.allowable_N,
                        units::N_to_kgf(c.capacity.allowable_N), md_margin(c.capacity.margin));
    } else {
      md += fmt::format("\nNo rated capacity: the robot file declares none, so there is no capacity check. Plate load "
                        "{:.2f} N ({}).",
                        c.capacity.applied_N, c.capacity.applied_where);
    }
    md += fmt::format(" The model itself supports {:.1f} N ({:.2f} kgf) of plate load in this case's direction, limited by {}. "
                      "Equilibrium residual {:.1e}.\n\n",
                      c.capacity.model_limited_N, units::N_to_kgf(c.capacity.model_limited_N), c.capacity.limiting,
                      c.checks.equilibrium_residual);
    return md;
  }

  std::string html_summary(const std::vector<const loads::Outcome*>& cases) const override {
    std::string h = "<h2>Load cases</h2><table><tr><th>case</th><th>load factor (g)</th><th>payload (kg)</th><th>max servo "
                    "torque (N m)</th><th>servo margin</th><th>plate load (N)</th><th>capacity margin</th><th>worst joint "
                    "(N)</th><th>result</th></tr>";
    BarChart torque{"Servo torque per case", "N m", {}, {}, {"leg1", "leg2", "leg3"}, {}};
    BarChart load{"Plate load per case", "N", {}, {}, {"legs on plate"}, {}};
    for (const loads::Outcome* o : cases) {
      const QuasiStaticOutcome& c = as_qs(*o);
      if (!c.ok()) {
        h += fmt::format("<tr><td>{}</td><td>{}</td><td>{:g}</td><td colspan=5>{}</td><td class=err>ERROR</td></tr>",
                         escape_html(c.name), load_factor(c), c.input.payload.mass_kg, escape_html(c.error));
        continue;
      }
      const loads::ServoMargin& ws = c.weakest_servo();
      h += fmt::format("<tr><td>{}</td><td>{}</td><td>{:g}</td><td>{:.4f} ({})</td><td>{}</td><td>{:.2f}</td><td>{}</td>"
                       "<td>{:.2f}</td><td class={}>{}</td></tr>",
                       escape_html(c.name), load_factor(c), c.input.payload.mass_kg, ws.torque_Nm, ws.name,
                       html_margin(ws.margin), c.capacity.applied_N, html_capacity_margin(c.capacity),
                       c.most_loaded_joint().force_B_N.norm(), c.pass() ? "pass" : "fail", c.pass() ? "pass" : "FAIL");
      torque.rows.push_back(c.name);
      torque.values.push_back({c.servos[0].torque_Nm, c.servos[1].torque_Nm, c.servos[2].torque_Nm});
      torque.limit.push_back(c.servos[0].stall_torque_Nm / c.input.factor_of_safety);
      load.rows.push_back(c.name);
      load.values.push_back({c.capacity.applied_N});
      // The rated load with its factor (none when the rating already has one), or no line.
      load.limit.push_back(!c.capacity.rated ? 0.0
                                             : c.capacity.allowable_N / (c.capacity.includes_factor_of_safety ? 1.0 : c.input.factor_of_safety));
    }
    h += "</table>";
    if (!torque.rows.empty()) h += "<p>" + svg_bars(torque) + "</p><p>" + svg_bars(load) + "</p>";
    return h;
  }

  std::string html_section(const loads::Outcome& o) const override {
    const QuasiStaticOutcome& c = as_qs(o);
    std::string h = fmt::format("<h3>{}</h3>", escape_html(c.name));
    if (!c.ok()) return h + "<p class=err>" + escape_html(c.error) + "</p>";
    h += "<p>" + escape_html(pose_text(c)) + ".";
    if (c.compliant) h += " " + escape_html(compliant_text(c));
    h += "</p>";
    if (c.robot) {
      // The robot at the case's pose, the most loaded joint marked.
      const dynamics::JointReaction& j = c.most_loaded_joint();
      h += robot_svg(*c.robot, c.config, {j.p_BJ_B, fmt::format("{} {:.1f} N", j.name(), j.force_B_N.norm())});
    }
    h += "<table><tr><th>servo</th><th>torque (N m)</th><th>torque (kg-cm)</th><th>stall (kg-cm)</th><th>margin</th>"
         "<th>gear torque (N m)</th><th>gear strength (N m)</th><th>gear margin</th>";
    h += c.compliant && c.compliant->equilibrium ? "<th>deflection (deg)</th></tr>" : "</tr>";
    for (const auto& s : c.servos) {
      h += fmt::format("<tr><td>{}</td><td>{:.4f}</td><td>{:.3f}</td><td>{:.2f}</td><td>{}</td><td>{:.4f}</td><td>{:.3f}</td>"
                       "<td>{}</td>",
                       s.name, s.torque_Nm, Nm_to_kgcm(s.torque_Nm), Nm_to_kgcm(s.stall_torque_Nm), html_margin(s.margin),
                       s.gear_torque_Nm, s.gear_strength_Nm, html_margin(s.gear_margin));
      h += std::isfinite(s.deflection_rad) ? fmt::format("<td>{:+.3f}</td></tr>", rad_to_deg(s.deflection_rad)) : "</tr>";
    }
    h += "</table>";
    if (!c.links.empty()) {
      h += "<table><tr><th>link</th><th>max axial (N)</th><th>max bending (N m)</th><th>max torsion (N m)</th>"
           "<th>max von Mises (MPa)</th><th>yield margin</th><th>ultimate margin</th><th>buckling margin</th></tr>";
      for (const loads::LinkResult& L : c.links) {
        const auto [n, b, t] = section_peaks(L);
        h += fmt::format("<tr><td>{}</td><td>{:.2f}</td><td>{:.4f}</td><td>{:.4f}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                         L.name, n, b, t, L.has_section ? fmt::format("{:.2f}", L.max_von_mises_Pa * 1e-6) : "-",
                         L.has_section ? html_margin(L.margin_yield) : "-", L.has_section ? html_margin(L.margin_ultimate) : "-",
                         L.buckling ? html_margin(L.buckling->margin) : "-");
      }
    }
    if (!c.servo_shafts.empty()) {
      h += "</table><table><tr><th>servo shaft</th><th>bending (N m)</th><th>torsion (N m)</th><th>von Mises (MPa)</th>"
           "<th>yield margin</th><th>ultimate margin</th></tr>";
      for (const auto& sh : c.servo_shafts) {
        h += fmt::format("<tr><td>{}</td><td>{:.4f}</td><td>{:.4f}</td><td>{:.2f}</td><td>{}</td><td>{}</td></tr>", sh.name, sh.bending_Nm,
                         sh.torsion_Nm, sh.von_mises_Pa * 1e-6, html_margin(sh.margin_yield), html_margin(sh.margin_ultimate));
      }
    }
    if (!c.joint_checks.empty()) {
      h += "</table><table><tr><th>joint</th><th>check</th><th>applied (N)</th><th>allowable (N)</th><th>margin</th></tr>";
      for (const auto& jc : c.joint_checks) {
        h += fmt::format("<tr><td>{}</td><td>{}</td><td>{:.2f}</td><td>{:.0f}</td><td>{}</td></tr>", jc.name, jc.check, jc.applied_N,
                         jc.allowable_N, html_margin(jc.margin));
      }
    }
    h += "</table><table><tr><th>joint</th><th>F<sub>x</sub></th><th>F<sub>y</sub></th><th>F<sub>z</sub></th>"
         "<th>|F| (N)</th><th>M<sub>x</sub></th><th>M<sub>y</sub></th><th>M<sub>z</sub> (N m)</th></tr>";
    for (const auto& j : c.joints) {
      h += fmt::format("<tr><td>{}</td><td>{:.3f}</td><td>{:.3f}</td><td>{:.3f}</td><td>{:.3f}</td><td>{:.4f}</td><td>{:.4f}</td>"
                       "<td>{:.4f}</td></tr>",
                       j.name(), j.force_B_N.x(), j.force_B_N.y(), j.force_B_N.z(), j.force_B_N.norm(), j.moment_B_Nm.x(),
                       j.moment_B_Nm.y(), j.moment_B_Nm.z());
    }
    return h + "</table>";
  }

  void files(const loads::Outcome& o, ReportFiles& f) const override {
    const QuasiStaticOutcome& c = as_qs(o);
    std::string& joints = f.table("joints.csv",
                                  "case,joint,kind,parent,child,point_x_m,point_y_m,point_z_m,force_x_N,force_y_N,force_z_N,"
                                  "force_magnitude_N,moment_x_Nm,moment_y_Nm,moment_z_Nm\n");
    std::string& servos = f.table("servos.csv", "case,servo,torque_Nm,stall_torque_Nm,margin,pass\n");
    if (!c.ok()) return;
    for (const auto& j : c.joints) {
      joints += fmt::format("{},{},{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", c.name,
                            j.name(), j.kind(), j.parent(), j.child(), j.p_BJ_B.x(), j.p_BJ_B.y(), j.p_BJ_B.z(),
                            j.force_B_N.x(), j.force_B_N.y(), j.force_B_N.z(), j.force_B_N.norm(), j.moment_B_Nm.x(),
                            j.moment_B_Nm.y(), j.moment_B_Nm.z());
    }
    for (const auto& s : c.servos) {
      servos += fmt::format("{},{},{:.9g},{:.9g},{},{}\n", c.name, s.name, s.torque_Nm, s.stall_torque_Nm,
                            std::isfinite(s.margin) ? fmt::format("{:.9g}", s.margin) : "inf",
                            s.margin >= 0 ? "true" : "false");
    }
  }
};
}  // namespace

const CaseKind& quasi_static_kind() {
  static const QuasiStaticKind kind;
  return kind;
}

}  // namespace stewie::studies
