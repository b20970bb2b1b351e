// type: fe_static: reading the case, and its sections of every report (the part coloured by
// von Mises in two views, a glTF with vertex colours, and every node's results as CSV).
#include <fmt/format.h>

#include <cmath>

#include "geometry/mesh_export.h"
#include "geometry/units.h"
#include "loads/fe/fe_static.h"
#include "studies/cases/case_kind.h"
#include "studies/cases/fe_case_reading.h"
#include "studies/input/case_reading.h"
#include "studies/report/fe_picture.h"
#include "studies/report/report_format.h"

namespace stewie::studies {
namespace {
using loads::FeStaticOutcome;
using nlohmann::json;

const FeStaticOutcome& as_fe(const loads::Outcome& o) { return static_cast<const FeStaticOutcome&>(o); }
std::string gltf_name(const loads::Outcome& o) { return case_file(o.name, "von_mises.gltf"); }
std::string csv_name(const loads::Outcome& o) { return case_file(o.name, "nodes.csv"); }

std::vector<double> surface_values(const FeStaticOutcome& c, bool stress) {
  std::vector<double> v;
  for (int n : c.surface.node_of) v.push_back(stress ? c.node_von_mises_Pa[n] : c.node_displacement_m[n].norm());
  return v;
}

class FeStaticKind final : public CaseKind {
 public:
  const char* type() const override { return loads::FeStaticAnalysis::kType; }

  std::vector<const MapSpec*> schema() const override {
    static const MapSpec m = case_spec(loads::FeStaticAnalysis::kType,
        "One part's stresses and deformation by finite elements (Gmsh C3D10, CalculiX) under a quasi-static case's joint "
        "reactions and inertia, or the paper's set-up (docs/fe.md).",
        [] {
          std::vector<KeySpec> k = fe_part_keys();
          k.push_back(optional_key("supports", "inertia_relief | paper", "", "inertia_relief",
                                   "inertia_relief: the balanced loads alone, held statically determinately; paper: the "
                                   "ball-joint seats fixed, as the paper's Ansys model"));
          k.push_back(optional_key("loads_from", "string", "", "",
                                   "a quasi_static case above this one (its pose, load factor, payload and plate force, and the "
                                   "reactions the mechanism solve gives), a transient (the instant of the largest force on the part's "
                                   "joints), or an envelope (its worst force on the part's joints); "
                                   "else this case's own keys below"));
          k.push_back(load_factor_key(false));
          k.push_back(rocket_accel_key());
          for (auto& p : payload_keys()) k.push_back(p);
          k.push_back(optional_key("plate_force_N", "[x, y, z]", "N", "[0, 0, 0]", "a force at the plate point, base frame"));
          k.push_back(pose_key("the pose the loads act in"));
          k.push_back(number_computed("yield_factor", "", 1.0, 10.0, "the study's", "factor on yield"));
          k.push_back(number_computed("ultimate_factor", "", 1.0, 10.0, "the study's", "factor on ultimate"));
          k.push_back(optional_key("convergence", "true | false", "", "false",
                                   "also solve at 2 and 1.41 times the mesh size and extrapolate (Richardson)"));
          k.push_back(optional_key("solver", "direct | iterative", "", "direct",
                                   "CalculiX's SPOOLES (direct), or its preconditioned conjugate gradients (large meshes)"));
          k.push_back(optional_key("reference", "mapping", "", "",
                                   "figures to set beside the answer: {source, max_von_mises_MPa, max_displacement_mm}"));
          return k;
        }());
    return {&m, &pose_spec(), &payload_spec(), &fe_reference_spec()};
  }

  std::unique_ptr<loads::Analysis> read(const ConfigNode& c, const std::string& name, const CaseDefaults& d) const override {
    loads::FeStaticCase fe;
    fe.name = name;
    read_fe_part(c, &fe.part, &fe.mesh, &fe.print_knockdown, &fe.cad_density);
    fe.supports = c.choice("supports", {"inertia_relief", "paper"}, "inertia_relief") == "paper"
                      ? loads::FeStaticCase::Supports::kPaper
                      : loads::FeStaticCase::Supports::kInertiaRelief;
    fe.loads_from = c.string("loads_from", "");
    if (!fe.loads_from.empty()) {
      for (const char* own : {"load_factor_g", "rocket_accel_g", "payload_kg", "payload", "plate_force_N", "pose"}) {
        if (c.has(own)) c.fail(own, fmt::format("no `{}` beside loads_from (the loads are case {}'s)", own, fe.loads_from));
      }
      const loads::Analysis* from = nullptr;
      std::string names;
      for (const auto& a : *d.earlier) {
        const std::string t = a->type();
        if (t != loads::QuasiStaticAnalysis::kType && t != loads::EnvelopeAnalysis::kType && t != loads::TransientAnalysis::kType) {
          continue;
        }
        names += (names.empty() ? "" : ", ") + a->name();
        if (a->name() == fe.loads_from) from = a.get();
      }
      if (!from) {
        c.fail("loads_from", fmt::format("the name of a quasi_static, transient or envelope case above this one ({})",
                                         names.empty() ? "there is none" : names));
      }
      if (from->type() == std::string(loads::QuasiStaticAnalysis::kType)) {
        fe.loads = static_cast<const loads::QuasiStaticAnalysis*>(from)->spec();
      } else if (from->type() == std::string(loads::TransientAnalysis::kType)) {
        fe.transient = static_cast<const loads::TransientAnalysis*>(from)->spec();
      } else {
        loads::EnvelopeCase env = static_cast<const loads::EnvelopeAnalysis*>(from)->spec();
        env.write_csv = false;  // the FE case needs its worst case only
        env.self_check_samples = 0;
        fe.envelope = env;
      }
    } else {
      fe.loads.name = name;
      fe.loads.gravity_B_mps2 = read_apparent_gravity(c, false);
      fe.loads.payload = read_payload(c);
      fe.loads.plate_force_B_N = c.vec3("plate_force_N", Eigen::Vector3d::Zero());
      if (fe.loads.plate_force_B_N.cwiseAbs().maxCoeff() > 1e5) c.fail("plate_force_N", "forces within +-1e5 N");
      fe.loads.pose = read_pose(c);
    }
    fe.loads.strength.yield = c.schema_number("yield_factor", d.yield_factor);
    fe.loads.strength.ultimate = c.schema_number("ultimate_factor", d.ultimate_factor);
    fe.convergence = c.boolean("convergence", false);
    fe.iterative_solver = c.choice("solver", {"direct", "iterative"}, "direct") == "iterative";
    fe.reference = read_fe_reference(c);
    return std::make_unique<loads::FeStaticAnalysis>(fe);
  }

  json to_json(const loads::Outcome& o) const override {
    const FeStaticOutcome& r = as_fe(o);
    json c;
    c["inputs"] = {{"part", r.input.part},
                   {"supports", r.input.supports == loads::FeStaticCase::Supports::kPaper ? "paper" : "inertia_relief"},
                   {"loads_from", r.input.loads_from},
                   {"load_factor_g", json_vec(r.input.loads.gravity_B_mps2 / units::kStandardGravity_mps2)},
                   {"plate_force_N", json_vec(r.input.loads.plate_force_B_N)},
                   {"mesh_size_m", r.input.mesh.size_m},
                   {"convergence", r.input.convergence}};
    if (!r.ok()) return c;
    c["part_label"] = r.part_label;
    c["loads_note"] = r.loads_note;
    c["mesh"] = fe_mesh_json(r.mesh);
    c["material"] = fe_material_json(r.material);
    json seats = json::array();
    for (const auto& s : r.seat_loads) {
      seats.push_back({{"seat", s.seat}, {"force_S_N", json_vec(s.force_S_N)}, {"moment_S_Nm", json_vec(s.moment_S_Nm)},
                       {"nodes", s.nodes}, {"area_m2", s.area_m2}});
    }
    c["seat_loads"] = seats;
    c["fixed_seats"] = r.fixed_seats;
    c["load_resultant_N"] = json_vec(r.load_resultant_N);
    c["load_moment_resultant_Nm"] = json_vec(r.load_moment_resultant_Nm);
    c["largest_load_N"] = r.largest_load_N;
    c["support_reaction_N"] = json_vec(r.support_reaction_N);
    c["max_von_mises_Pa"] = r.max_von_mises_Pa;
    c["max_von_mises_at"] = fe_location_json(r.max_von_mises_at);
    c["max_displacement_m"] = r.max_displacement_m;
    c["max_displacement_at"] = fe_location_json(r.max_displacement_at);
    c["margin_yield"] = json_number(r.margin_yield);
    c["margin_ultimate"] = json_number(r.margin_ultimate);
    c["beam_von_mises_Pa"] = r.beam_von_mises_Pa;
    c["governs"] = r.governs;
    if (!r.convergence.empty()) {
      json pts = json::array();
      for (const auto& p : r.convergence) {
        pts.push_back({{"size_m", p.size_m}, {"elements", p.elements}, {"max_von_mises_Pa", p.max_von_mises_Pa},
                       {"max_displacement_m", p.max_displacement_m}});
      }
      c["convergence"] = {{"meshes", pts},
                          {"extrapolated_von_mises_Pa", json_number(r.extrapolated_von_mises_Pa)},
                          {"extrapolated_displacement_m", json_number(r.extrapolated_displacement_m)},
                          {"discretisation_error_von_mises", json_number(r.discretisation_error_von_mises)},
                          {"discretisation_error_displacement", json_number(r.discretisation_error_displacement)},
                          {"note", r.convergence_note}};
    }
    if (!r.input.reference.source.empty()) {
      c["reference"] = {{"source", r.input.reference.source},
                        {"max_von_mises_Pa", json_number(r.input.reference.max_von_mises_Pa)},
                        {"max_displacement_m", json_number(r.input.reference.max_displacement_m)}};
    }
    c["mesh_seconds"] = r.mesh.mesh_seconds;
    c["solve_seconds"] = r.solve_seconds;
    return c;
  }

  doc::Block summary(const std::vector<const loads::Outcome*>& cases) const override {
    doc::Block b;
    b.heading(2, "Parts by finite elements: stresses");
    b.paragraph("Each part's solid meshed in ten-node tetrahedra (Gmsh) and solved by CalculiX under the mechanism's loads "
                "(docs/fe.md). Margins against yield and ultimate with the study's factors.");
    doc::Table t{{"case", "part", "supports", "max von Mises (MPa)", "where", "margin (yield)", "max deformation (mm)",
                  "nodes / C3D10", "result"},
                 {}};
    for (const loads::Outcome* o : cases) {
      const FeStaticOutcome& c = as_fe(*o);
      if (!c.ok()) {
        t.rows.push_back(error_row({c.name}, c.error, t.header.size()));
        continue;
      }
      t.row({c.name, c.part_label, c.input.supports == loads::FeStaticCase::Supports::kPaper ? "paper" : "inertia relief",
             fmt::format("{:.4g}", units::Pa_to_MPa(c.max_von_mises_Pa)), c.max_von_mises_at.feature, margin_text(c.margin_yield),
             fmt::format("{:.4g}", units::m_to_mm(c.max_displacement_m)), fmt::format("{} / {}", c.mesh.nodes, c.mesh.elements),
             verdict_text(c.pass())});
    }
    b.table(std::move(t));
    return b;
  }

  doc::Block section(const loads::Outcome& o) const override {
    const FeStaticOutcome& c = as_fe(o);
    doc::Block b;
    b.heading(3, c.name);
    if (!c.ok()) return b.paragraph(error_text(c.error));
    b.paragraph(doc::Text(c.headline + ". Loads: " + c.loads_note + ". ") + c.governs + ". Every node: " + doc::code(csv_name(o)) + "; coloured part: " +
                doc::code(gltf_name(o)) + ".");
    b.table(fe_mesh_table(c.mesh, c.material));
    doc::Table seats{{"seat", "force (N, part frame)", "moment (N m, about the joint)", "nodes", "area (mm^2)"}, {}};
    for (const auto& s : c.seat_loads) {
      seats.row({s.seat, format_vec(s.force_S_N, "{:.4g}"), format_vec(s.moment_S_Nm, "{:.3g}"), std::to_string(s.nodes),
                 fmt::format("{:.3g}", units::m2_to_mm2(s.area_m2))});
    }
    for (const auto& s : c.fixed_seats) seats.row({s, "held (supports: paper)", "", "", ""});
    b.table(std::move(seats));
    b.paragraph(fmt::format("Balance: the loads sum to {} N and {} N m against a largest load of {:.4g} N; the supports carry "
                            "{} N.",
                            format_vec(c.load_resultant_N, "{:.3g}"), format_vec(c.load_moment_resultant_Nm, "{:.3g}"),
                            c.largest_load_N,
                            format_vec(c.support_reaction_N, "{:.3g}")));
    b.paragraph("Von Mises stress (MPa), top and side:");
    b.figure(svg_surface_field(c.surface, surface_values(c, true), units::Pa_to_MPa(1.0), "MPa"));
    b.paragraph("Deformation (mm), top and side:");
    b.figure(svg_surface_field(c.surface, surface_values(c, false), units::m_to_mm(1.0), "mm"));
    if (!c.convergence.empty()) {
      doc::Table t{{"mesh size (mm)", "C3D10", "max von Mises (MPa)", "max deformation (mm)"}, {}};
      for (const auto& p : c.convergence) {
        t.row({fmt::format("{:.3g}", units::m_to_mm(p.size_m)), std::to_string(p.elements),
               fmt::format("{:.5g}", units::Pa_to_MPa(p.max_von_mises_Pa)),
               fmt::format("{:.5g}", units::m_to_mm(p.max_displacement_m))});
      }
      auto value = [](double v, double scale, const char* f) { return std::isfinite(v) ? fmt::format(fmt::runtime(f), v * scale) : std::string("-"); };
      t.row({"extrapolated (Richardson)", "", value(c.extrapolated_von_mises_Pa, units::Pa_to_MPa(1.0), "{:.5g}"),
             value(c.extrapolated_displacement_m, units::m_to_mm(1.0), "{:.5g}")});
      t.row({"discretisation error (GCI, finest)", "", value(c.discretisation_error_von_mises, 100.0, "{:.2g} %"),
             value(c.discretisation_error_displacement, 100.0, "{:.2g} %")});
      b.table(std::move(t));
      if (!c.convergence_note.empty()) b.paragraph(c.convergence_note);
    }
    const loads::fe::Reference& ref = c.input.reference;
    if (!ref.source.empty()) {
      doc::Table t{{"", "stewie", ref.source, "ratio"}, {}};
      if (std::isfinite(ref.max_von_mises_Pa)) {
        t.row({"max von Mises (MPa)", fmt::format("{:.4g}", units::Pa_to_MPa(c.max_von_mises_Pa)),
               fmt::format("{:.4g}", units::Pa_to_MPa(ref.max_von_mises_Pa)),
               fmt::format("{:.3g}", c.max_von_mises_Pa / ref.max_von_mises_Pa)});
      }
      if (std::isfinite(ref.max_displacement_m)) {
        t.row({"max deformation (mm)", fmt::format("{:.4g}", units::m_to_mm(c.max_displacement_m)),
               fmt::format("{:.4g}", units::m_to_mm(ref.max_displacement_m)),
               fmt::format("{:.3g}", c.max_displacement_m / ref.max_displacement_m)});
      }
      b.table(std::move(t));
    }
    return b;
  }

  void files(const loads::Outcome& o, ReportFiles& f) const override {
    const FeStaticOutcome& c = as_fe(o);
    if (!c.ok()) return;
    std::string csv = "node,x_S_m,y_S_m,z_S_m,ux_m,uy_m,uz_m,von_mises_Pa\n";
    for (std::size_t i = 0; i < c.node_p_S_m.size(); ++i) {
      const auto& p = c.node_p_S_m[i];
      const auto& u = c.node_displacement_m[i];
      csv += fmt::format("{},{:.9g},{:.9g},{:.9g},{:.6e},{:.6e},{:.6e},{:.6e}\n", i + 1, p.x(), p.y(), p.z(), u.x(), u.y(), u.z(),
                         c.node_von_mises_Pa[i]);
    }
    f.add(csv_name(o), std::move(csv));
    f.add(gltf_name(o), fe_field_gltf(c.part_label, c.surface, surface_values(c, true)));
  }
};
}  // namespace

const CaseKind& fe_static_kind() {
  static const FeStaticKind kind;
  return kind;
}

}  // namespace stewie::studies
