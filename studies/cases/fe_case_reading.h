#pragma once
// What the two FE case kinds (fe_static, fe_modal) read and render alike: the part and its
// mesh, the material, the comparison figures, and the coloured part as glTF.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "loads/fe/fe_result.h"
#include "studies/input/config.h"
#include "studies/input/schema.h"
#include "studies/report/document.h"

namespace stewie::studies {

/// part, mesh_size_mm, seat_width_mm, load_radius_mm, print_knockdown, mass.
std::vector<KeySpec> fe_part_keys();
void read_fe_part(const ConfigNode& c, std::string* part, loads::fe::MeshSpec* mesh, double* knockdown, bool* cad_density);
/// `reference: {source, max_von_mises_MPa, max_displacement_mm, first_frequency_Hz}`.
const MapSpec& fe_reference_spec();
loads::fe::Reference read_fe_reference(const ConfigNode& c);

nlohmann::json fe_mesh_json(const loads::fe::MeshInfo& m);
nlohmann::json fe_material_json(const loads::fe::ModelMaterial& m);
nlohmann::json fe_location_json(const loads::fe::Location& l);
/// The mesh's and the material's figures, one table.
doc::Table fe_mesh_table(const loads::fe::MeshInfo& m, const loads::fe::ModelMaterial& mat);
/// The part's surface coloured by `value` (one per surface vertex), as a glTF document.
std::string fe_field_gltf(const std::string& name, const loads::fe::Surface& s, const std::vector<double>& value);

}  // namespace stewie::studies
