#include "studies/cases/fe_case_reading.h"

#include <fmt/format.h>

#include <cmath>

#include "geometry/mesh_export.h"
#include "geometry/units.h"
#include "studies/report/fe_picture.h"
#include "studies/report/report_format.h"

namespace stewie::studies {

std::vector<KeySpec> fe_part_keys() {
  return {required_key("part", "string", "",
                       "plate, legN.crank, legN.rod (their heaviest part), BODY.PART (leg1.crank.link1) or a plate part's name"),
          number("mesh_size_mm", "mm", 0.1, 50.0, 2.0, "the element size; a third of it at each joint's seat"),
          number("seat_width_mm", "mm", 0.0, 20.0, 1.0,
                 "how far beyond the nearest surface a joint's seat reaches (ball: from its centre; pin: from its axis)"),
          number("load_radius_mm", "mm", 0.1, 500.0, 15.0, "the plate's top-face patch around the plate point that the "
                 "payload and plate force act on"),
          number_computed("print_knockdown", "", 0.01, 1.0, "0.5 for ABS, PLA, PETG, nylon; 1 otherwise",
                          "E, yield and ultimate times this: a printed part's weaker direction, across its layers (ASSUMPTION)"),
          optional_key("mass", "declared | cad", "", "declared",
                       "declared: the density that gives the part its declared mass (the model's); cad: the material's")};
}

void read_fe_part(const ConfigNode& c, std::string* part, loads::fe::MeshSpec* mesh, double* knockdown, bool* cad_density) {
  *part = c.string("part");
  mesh->size_m = units::mm_to_m(c.schema_number("mesh_size_mm"));
  mesh->seat_width_m = units::mm_to_m(c.schema_number("seat_width_mm"));
  mesh->load_radius_m = units::mm_to_m(c.schema_number("load_radius_mm"));
  *knockdown = c.has("print_knockdown") ? c.schema_number("print_knockdown", 1.0) : -1.0;
  *cad_density = c.choice("mass", {"declared", "cad"}, "declared") == "cad";
}

const MapSpec& fe_reference_spec() {
  static const MapSpec m{"cases[] (type: fe_static, fe_modal).reference",
                         "Figures from elsewhere (the paper's Ansys results) set beside stewie's in the report.",
                         {required_key("source", "string", "", "where they come from"),
                          optional_key("max_von_mises_MPa", "number", "MPa", "", "fe_static: the peak von Mises stress"),
                          optional_key("max_displacement_mm", "number", "mm", "", "fe_static: the largest deformation"),
                          optional_key("first_frequency_Hz", "number", "Hz", "", "fe_modal: the first natural frequency")}};
  return m;
}

loads::fe::Reference read_fe_reference(const ConfigNode& c) {
  loads::fe::Reference r;
  const auto m = c.optional_map("reference");
  if (!m) return r;
  m->expect(fe_reference_spec());
  r.source = m->string("source");
  if (m->has("max_von_mises_MPa")) r.max_von_mises_Pa = units::MPa_to_Pa(m->number_in("max_von_mises_MPa", 0.0, 1e6));
  if (m->has("max_displacement_mm")) r.max_displacement_m = units::mm_to_m(m->number_in("max_displacement_mm", 0.0, 1e6));
  if (m->has("first_frequency_Hz")) r.first_frequency_Hz = m->number_in("first_frequency_Hz", 0.0, 1e9);
  m->finish();
  return r;
}

nlohmann::json fe_mesh_json(const loads::fe::MeshInfo& m) {
  return {{"source", m.source},         {"element", "C3D10"},           {"nodes", m.nodes},
          {"elements", m.elements},     {"size_m", m.size_m},           {"joint_size_m", m.joint_size_m},
          {"quality_min", m.quality_min}, {"quality_mean", m.quality_mean}, {"quality_measure", "radius ratio 3 r_in / R_circ"},
          {"volume_m3", m.volume_m3}};
}

nlohmann::json fe_material_json(const loads::fe::ModelMaterial& m) {
  return {{"name", m.name},         {"E_Pa", m.E_Pa},         {"nu", m.nu},
          {"density_kgpm3", m.rho_kgpm3}, {"yield_Pa", m.yield_Pa}, {"ultimate_Pa", m.ultimate_Pa},
          {"print_knockdown", m.knockdown}, {"printed", m.printed}, {"mass_kg", m.mass_kg},
          {"density_basis", m.density_basis}};
}

nlohmann::json fe_location_json(const loads::fe::Location& l) {
  return {{"p_S_m", json_vec(l.p_S_m)}, {"feature", l.feature}, {"nearest_seat_m", l.distance_m}};
}

doc::Table fe_mesh_table(const loads::fe::MeshInfo& m, const loads::fe::ModelMaterial& mat) {
  doc::Table t{{"mesh", "", "material", ""}, {}};
  t.row({"meshed from", m.source, "material", mat.name + (mat.printed ? " (printed)" : "")});
  t.row({"nodes / C3D10", fmt::format("{} / {}", m.nodes, m.elements), "E (GPa), nu",
         fmt::format("{:.4g}, {:.3g}", units::Pa_to_GPa(mat.E_Pa), mat.nu)});
  t.row({"size (mm), at joints", fmt::format("{:.3g}, {:.3g}", units::m_to_mm(m.size_m), units::m_to_mm(m.joint_size_m)),
         "yield / ultimate (MPa)", fmt::format("{:.4g} / {:.4g}", units::Pa_to_MPa(mat.yield_Pa), units::Pa_to_MPa(mat.ultimate_Pa))});
  t.row({"radius ratio min / mean", fmt::format("{:.3f} / {:.3f}", m.quality_min, m.quality_mean), "print knockdown",
         fmt::format("{:.3g}", mat.knockdown)});
  t.row({"volume (mm^3)", fmt::format("{:.6g}", units::m3_to_mm3(m.volume_m3)), "density (kg/m^3), mass (g)",
         fmt::format("{:.4g}, {:.4g}: {}", mat.rho_kgpm3, units::kg_to_g(mat.mass_kg), mat.density_basis)});
  return t;
}

std::string fe_field_gltf(const std::string& name, const loads::fe::Surface& s, const std::vector<double>& value) {
  geometry::TriangleMesh mesh;
  mesh.name = name;
  mesh.vertices = s.vertices_S_m;
  mesh.triangles = s.triangles;
  double lo = 0, hi = 0;
  if (!value.empty()) lo = *std::min_element(value.begin(), value.end()), hi = *std::max_element(value.begin(), value.end());
  geometry::PlacedMesh placed;
  placed.name = name;
  placed.mesh = &mesh;
  placed.X_WM = Eigen::Isometry3d::Identity();
  for (double v : value) placed.vertex_rgb.push_back(field_rgb(v, lo, hi));
  return geometry::gltf_document({placed});
}

}  // namespace stewie::studies
