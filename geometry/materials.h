#pragma once
// Engineering materials: density, elastic constants and strengths.

#include <optional>
#include <string>
#include <vector>

namespace stewie::geometry {

struct Material {
  std::string name;        ///< the key a robot file uses, e.g. "Al6061"
  double density_kgpm3;    ///< nominal density, kg/m^3
  double youngs_Pa;        ///< Young's modulus E
  double shear_Pa;         ///< shear modulus G
  double yield_Pa;         ///< tensile yield strength (0.2 % offset; polymers: tensile strength at yield)
  double ultimate_Pa;      ///< ultimate tensile strength
  std::string source;      ///< where the numbers come from
};

/// The built-in materials table.
const std::vector<Material>& materials();
/// Looks a material up by name (case-insensitive); nullopt when unknown.
std::optional<Material> find_material(const std::string& name);
/// The names of all materials, comma-separated, for error messages.
std::string material_names();

}  // namespace stewie::geometry
