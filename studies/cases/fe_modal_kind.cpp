// type: fe_modal: reading the case, and its sections of every report (each mode's shape on the
// part, coloured by its displacement, in two views).
#include <fmt/format.h>

#include <cmath>

#include "geometry/units.h"
#include "loads/fe/fe_modal.h"
#include "studies/cases/case_kind.h"
#include "studies/cases/fe_case_reading.h"
#include "studies/input/case_reading.h"
#include "studies/report/fe_picture.h"
#include "studies/report/report_format.h"

namespace stewie::studies {
namespace {
using loads::FeModalOutcome;
using nlohmann::json;

const FeModalOutcome& as_fe(const loads::Outcome& o) { return static_cast<const FeModalOutcome&>(o); }
std::string csv_name(const loads::Outcome& o) { return case_file(o.name, "fe_modes.csv"); }
std::string gltf_name(const loads::Outcome& o) { return case_file(o.name, "mode1.gltf"); }

// A mode drawn on the part: displaced by 8 % of the part's size at its largest, coloured by
// the displacement's size.
std::string svg_mode(const FeModalOutcome& c, const loads::FeMode& m) {
  double size = 0;
  for (const auto& v : c.surface.vertices_S_m) size = std::max(size, v.norm());
  std::vector<Eigen::Vector3d> moved;
  std::vector<double> value;
  for (std::size_t i = 0; i < c.surface.vertices_S_m.size(); ++i) {
    moved.push_back(c.surface.vertices_S_m[i] + 0.08 * size * m.surface_shape[i]);
    value.push_back(m.surface_shape[i].norm());
  }
  return svg_surface_field(c.surface, value, 1.0, "relative", &moved);
}

class FeModalKind final : public CaseKind {
 public:
  const char* type() const override { return loads::FeModalAnalysis::kType; }

  std::vector<const MapSpec*> schema() const override {
    static const MapSpec m = case_spec(loads::FeModalAnalysis::kType,
        "One part's natural frequencies and mode shapes by finite elements (Gmsh C3D10, CalculiX), free or with its "
        "ball-joint seats fixed as the paper did (docs/fe.md).",
        [] {
          std::vector<KeySpec> k = fe_part_keys();
          k.push_back(optional_key("supports", "paper | free", "", "paper",
                                   "paper: the ball-joint seats fixed; free: the part alone (its six rigid motions set apart)"));
          k.push_back(integer("modes", 1, 50, 5, "elastic modes to find"));
          k.push_back(number("min_frequency_Hz", "Hz", 0.0, 1e6, 0.0, "the first mode must be above it (0: no check)"));
          k.push_back(optional_key("reference", "mapping", "", "", "figures to set beside the answer: {source, first_frequency_Hz}"));
          return k;
        }());
    return {&m, &fe_reference_spec()};
  }

  std::unique_ptr<loads::Analysis> read(const ConfigNode& c, const std::string& name, const CaseDefaults&) const override {
    loads::FeModalCase fe;
    fe.name = name;
    read_fe_part(c, &fe.part, &fe.mesh, &fe.print_knockdown, &fe.cad_density);
    fe.supports = c.choice("supports", {"paper", "free"}, "paper") == "free" ? loads::FeModalCase::Supports::kFree
                                                                          : loads::FeModalCase::Supports::kPaper;
    fe.modes = static_cast<int>(c.schema_integer("modes"));
    fe.min_frequency_Hz = c.schema_number("min_frequency_Hz");
    fe.reference = read_fe_reference(c);
    return std::make_unique<loads::FeModalAnalysis>(fe);
  }

  json to_json(const loads::Outcome& o) const override {
    const FeModalOutcome& r = as_fe(o);
    json c;
    c["inputs"] = {{"part", r.input.part},
                   {"supports", r.input.supports == loads::FeModalCase::Supports::kPaper ? "paper" : "free"},
                   {"modes", r.input.modes},
                   {"mesh_size_m", r.input.mesh.size_m},
                   {"min_frequency_Hz", r.input.min_frequency_Hz}};
    if (!r.ok()) return c;
    c["part_label"] = r.part_label;
    c["mesh"] = fe_mesh_json(r.mesh);
    c["material"] = fe_material_json(r.material);
    c["fixed_seats"] = r.fixed_seats;
    c["rigid_modes"] = r.rigid_modes;
    json modes = json::array();
    for (const auto& m : r.modes) {
      modes.push_back({{"frequency_Hz", m.frequency_Hz}, {"participation", m.participation}, {"effective_mass", m.effective_mass}});
    }
    c["modes"] = modes;
    c["effective_mass_units"] = {"kg", "kg", "kg", "kg m^2", "kg m^2", "kg m^2"};
    c["total_effective_mass"] = r.total_mass;
    c["margin"] = json_number(r.margin);
    if (!r.input.reference.source.empty()) {
      c["reference"] = {{"source", r.input.reference.source},
                        {"first_frequency_Hz", json_number(r.input.reference.first_frequency_Hz)}};
    }
    c["mesh_seconds"] = r.mesh.mesh_seconds;
    c["solve_seconds"] = r.solve_seconds;
    return c;
  }

  doc::Block summary(const std::vector<const loads::Outcome*>& cases) const override {
    doc::Block b;
    b.heading(2, "Parts by finite elements: modes");
    doc::Table t{{"case", "part", "supports", "modes (Hz)", "min (Hz)", "nodes / C3D10", "result"}, {}};
    for (const loads::Outcome* o : cases) {
      const FeModalOutcome& c = as_fe(*o);
      if (!c.ok()) {
        t.rows.push_back(error_row({c.name}, c.error, t.header.size()));
        continue;
      }
      std::string f;
      for (const auto& m : c.modes) f += fmt::format("{}{:.1f}", f.empty() ? "" : ", ", m.frequency_Hz);
      t.row({c.name, c.part_label, c.input.supports == loads::FeModalCase::Supports::kPaper ? "ball seats fixed" : "free", f,
             c.input.min_frequency_Hz > 0 ? fmt::format("{:g}", c.input.min_frequency_Hz) : "-",
             fmt::format("{} / {}", c.mesh.nodes, c.mesh.elements), verdict_text(c.pass())});
    }
    b.table(std::move(t));
    return b;
  }

  doc::Block section(const loads::Outcome& o) const override {
    const FeModalOutcome& c = as_fe(o);
    doc::Block b;
    b.heading(3, c.name);
    if (!c.ok()) return b.paragraph(error_text(c.error));
    b.paragraph(doc::Text(c.headline + ". ") +
                (c.rigid_modes ? fmt::format("{} rigid motions near 0 Hz set apart. ", c.rigid_modes) : std::string()) +
                "Modes: " + doc::code(csv_name(o)) + "; the first mode's shape coloured: " + doc::code(gltf_name(o)) + ".");
    b.table(fe_mesh_table(c.mesh, c.material));
    doc::Table t{{"mode", "f (Hz)", "participation x, y, z", "eff. mass x, y, z (g)", "shape (top, side; the first three)"}, {}};
    for (std::size_t i = 0; i < c.modes.size(); ++i) {
      const auto& m = c.modes[i];
      t.row({std::to_string(i + 1), fmt::format("{:.2f}", m.frequency_Hz),
             fmt::format("{:.3g}, {:.3g}, {:.3g}", m.participation[0], m.participation[1], m.participation[2]),
             fmt::format("{:.3g}, {:.3g}, {:.3g}", units::kg_to_g(m.effective_mass[0]), units::kg_to_g(m.effective_mass[1]),
                         units::kg_to_g(m.effective_mass[2])),
             i < 3 ? doc::picture(svg_mode(c, m)) : doc::Cell("")});
    }
    b.table(std::move(t));
    const loads::fe::Reference& ref = c.input.reference;
    if (!ref.source.empty() && std::isfinite(ref.first_frequency_Hz)) {
      doc::Table r{{"", "stewie", ref.source, "ratio"}, {}};
      r.row({"first mode (Hz)", fmt::format("{:.5g}", c.modes.front().frequency_Hz), fmt::format("{:.5g}", ref.first_frequency_Hz),
             fmt::format("{:.3g}", c.modes.front().frequency_Hz / ref.first_frequency_Hz)});
      b.table(std::move(r));
    }
    return b;
  }

  void files(const loads::Outcome& o, ReportFiles& f) const override {
    const FeModalOutcome& c = as_fe(o);
    if (!c.ok()) return;
    std::string csv = "mode,frequency_Hz,part_x,part_y,part_z,part_rx,part_ry,part_rz,meff_x_kg,meff_y_kg,meff_z_kg,"
                      "meff_rx_kgm2,meff_ry_kgm2,meff_rz_kgm2\n";
    for (std::size_t i = 0; i < c.modes.size(); ++i) {
      const auto& m = c.modes[i];
      csv += fmt::format("{},{:.9g}", i + 1, m.frequency_Hz);
      for (double v : m.participation) csv += fmt::format(",{:.6g}", v);
      for (double v : m.effective_mass) csv += fmt::format(",{:.6g}", v);
      csv += "\n";
    }
    f.add(csv_name(o), std::move(csv));
    std::vector<double> value;
    for (const auto& v : c.modes.front().surface_shape) value.push_back(v.norm());
    f.add(gltf_name(o), fe_field_gltf(c.part_label + " mode 1", c.surface, value));
  }
};
}  // namespace

const CaseKind& fe_modal_kind() {
  static const FeModalKind kind;
  return kind;
}

}  // namespace stewie::studies
