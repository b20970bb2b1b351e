// type: quasi_static: reading the case, and its sections of every report.
#include <array>
#include <fmt/format.h>

#include "geometry/units.h"
#include "studies/cases/case_kind.h"
#include "studies/input/case_reading.h"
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
using units::Pa_to_MPa;
using units::rad_to_deg;

const QuasiStaticOutcome& as_qs(const loads::Outcome& o) { return static_cast<const QuasiStaticOutcome&>(o); }

constexpr const char* kNoRatedCapacity =
    "no rated capacity: the robot file declares none (capacity or capacity_kgf), so there is no capacity check; "
    "applied_N is the plate load along its normal, model_limited_N what the model itself supports";

// The capacity margin for a table: "none" when the robot has no rating.
doc::Text capacity_margin(const loads::Capacity& cap) { return cap.rated ? margin_text(cap.margin) : doc::Text("none"); }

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

  doc::Block summary(const std::vector<const loads::Outcome*>& cases) const override {
    doc::Block b;
    b.heading(2, "Load cases");
    b.paragraph("Margin = allowable / (factor of safety x applied) - 1; a case passes when every margin is >= 0. Servo "
                "allowable is the stall torque; capacity allowable is the robot's rated load, against the resultant force the "
                "legs put on the plate.");
    doc::Table t{{"case", "load factor (g)", "payload (kg)", "worst joint", "force (N)", "max servo torque (N m / kg-cm)",
                  "servo margin", "plate load (N)", "capacity margin", "result"},
                 {}};
    BarChart torque{"Servo torque per case", "N m", {}, {}, {"leg1", "leg2", "leg3"}, {}};
    BarChart load{"Plate load per case", "N", {}, {}, {"legs on plate"}, {}};
    for (const loads::Outcome* o : cases) {
      const QuasiStaticOutcome& c = as_qs(*o);
      if (!c.ok()) {
        t.rows.push_back(error_row({c.name, load_factor(c), fmt::format("{:g}", c.input.payload.mass_kg)}, c.error, t.header.size()));
        continue;
      }
      const dynamics::JointReaction& worst = c.most_loaded_joint();
      const loads::ServoMargin& ws = c.weakest_servo();
      t.row({c.name, load_factor(c), fmt::format("{:g}", c.input.payload.mass_kg), worst.name(),
             fmt::format("{:.2f}", worst.force_B_N.norm()),
             fmt::format("{:.4f} / {:.3f} ({})", ws.torque_Nm, Nm_to_kgcm(ws.torque_Nm), ws.name), margin_text(ws.margin),
             fmt::format("{:.2f}", c.capacity.applied_N), capacity_margin(c.capacity), verdict_text(c.pass())});
      torque.rows.push_back(c.name);
      torque.values.push_back({c.servos[0].torque_Nm, c.servos[1].torque_Nm, c.servos[2].torque_Nm});
      torque.limit.push_back(c.servos[0].stall_torque_Nm / c.input.factor_of_safety);
      load.rows.push_back(c.name);
      load.values.push_back({c.capacity.applied_N});
      // The rated load with its factor (none when the rating already has one), or no line.
      load.limit.push_back(!c.capacity.rated ? 0.0
                                             : c.capacity.allowable_N / (c.capacity.includes_factor_of_safety ? 1.0 : c.input.factor_of_safety));
    }
    b.table(std::move(t));
    if (!torque.rows.empty()) b.figure(svg_bars(torque)).figure(svg_bars(load));
    return b;
  }

  doc::Block section(const loads::Outcome& o) const override {
    const QuasiStaticOutcome& c = as_qs(o);
    doc::Block b;
    b.heading(3, c.name);
    if (!c.ok()) return b.paragraph(error_text(c.error));
    b.paragraph(fmt::format("{}. Factor of safety {:g}.", pose_text(c), c.input.factor_of_safety));
    if (c.compliant) b.paragraph(compliant_text(c));
    if (c.robot) {
      // The robot at the case's pose, the most loaded joint marked.
      const dynamics::JointReaction& j = c.most_loaded_joint();
      b.figure(robot_svg(*c.robot, c.config, {j.p_BJ_B, fmt::format("{} {:.1f} N", j.name(), j.force_B_N.norm())}));
    }
    doc::Table joints{{"joint", "force [x, y, z] (N)", "abs (N)", "moment [x, y, z] (N m)"}, {}};
    for (const auto& j : c.joints) {
      joints.row({j.name(), format_vec(j.force_B_N, "{:.3f}"), fmt::format("{:.3f}", j.force_B_N.norm()),
                  format_vec(j.moment_B_Nm, "{:.4f}")});
    }
    b.table(std::move(joints));
    const bool deflection = c.compliant && c.compliant->equilibrium;
    doc::Table servos{{"servo", "torque (N m)", "torque (kg-cm)", "stall (kg-cm)", "margin", "gear torque (N m)",
                       "gear strength (N m)", "gear margin"},
                      {}};
    if (deflection) servos.header.push_back("deflection (deg)");
    for (const auto& s : c.servos) {
      std::vector<doc::Cell> row = {s.name,
                                    fmt::format("{:.4f}", s.torque_Nm),
                                    fmt::format("{:.3f}", Nm_to_kgcm(s.torque_Nm)),
                                    fmt::format("{:.2f}", Nm_to_kgcm(s.stall_torque_Nm)),
                                    margin_text(s.margin),
                                    fmt::format("{:.4f}", s.gear_torque_Nm),
                                    fmt::format("{:.3f}", s.gear_strength_Nm),
                                    margin_text(s.gear_margin)};
      if (std::isfinite(s.deflection_rad)) row.emplace_back(fmt::format("{:+.3f}", rad_to_deg(s.deflection_rad)));
      servos.row(std::move(row));
    }
    b.table(std::move(servos));
    if (!c.links.empty()) {
      doc::Table links{{"link", "max axial (N)", "max bending (N m)", "max torsion (N m)", "max von Mises (MPa)", "yield margin",
                        "ultimate margin", "buckling margin"},
                       {}};
      for (const loads::LinkResult& L : c.links) {
        const auto [n, bend, t] = section_peaks(L);
        links.row({L.name, fmt::format("{:.2f}", n), fmt::format("{:.4f}", bend), fmt::format("{:.4f}", t),
                   L.has_section ? fmt::format("{:.2f}", Pa_to_MPa(L.max_von_mises_Pa)) : "-",
                   L.has_section ? margin_text(L.margin_yield) : "-", L.has_section ? margin_text(L.margin_ultimate) : "-",
                   L.buckling ? margin_text(L.buckling->margin) : "-"});
      }
      b.table(std::move(links));
    }
    if (!c.servo_shafts.empty()) {
      doc::Table shafts{{"servo shaft", "bending (N m)", "torsion (N m)", "von Mises (MPa)", "yield margin", "ultimate margin"}, {}};
      for (const auto& sh : c.servo_shafts) {
        shafts.row({sh.name, fmt::format("{:.4f}", sh.bending_Nm), fmt::format("{:.4f}", sh.torsion_Nm),
                    fmt::format("{:.2f}", Pa_to_MPa(sh.von_mises_Pa)), margin_text(sh.margin_yield), margin_text(sh.margin_ultimate)});
      }
      b.table(std::move(shafts));
    }
    if (!c.joint_checks.empty()) {
      doc::Table checks{{"joint", "check", "applied (N)", "allowable (N)", "margin"}, {}};
      for (const auto& jc : c.joint_checks) {
        checks.row({jc.name, jc.check, fmt::format("{:.2f}", jc.applied_N), fmt::format("{:.0f}", jc.allowable_N),
                    margin_text(jc.margin)});
      }
      b.table(std::move(checks));
    }
    doc::Text capacity;
    if (c.capacity.rated) {
      capacity = fmt::format("Rated capacity ({}{}): {:.2f} N applied ({}) against {:.2f} N ({:.2f} kgf): margin ", c.capacity.basis,
                             c.capacity.includes_factor_of_safety ? ", factor of safety included" : "", c.capacity.applied_N,
                             c.capacity.applied_where, c.capacity.allowable_N, units::N_to_kgf(c.capacity.allowable_N)) +
                 margin_text(c.capacity.margin) + ".";
    } else {
      capacity = fmt::format("No rated capacity: the robot file declares none, so there is no capacity check. Plate load {:.2f} N ({}).",
                             c.capacity.applied_N, c.capacity.applied_where);
    }
    b.paragraph(capacity + fmt::format(" The model itself supports {:.1f} N ({:.2f} kgf) of plate load in this case's direction, "
                                       "limited by {}. Equilibrium residual {:.1e}.",
                                       c.capacity.model_limited_N, units::N_to_kgf(c.capacity.model_limited_N),
                                       c.capacity.limiting, c.checks.equilibrium_residual));
    return b;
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
