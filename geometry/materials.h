#pragma once
// Engineering materials and their densities.

#include <optional>
#include <string>
#include <vector>

namespace stewie::geometry {

struct Material {
  std::string name;      ///< the key a robot file uses, e.g. "Al6061"
  double density_kgpm3;  ///< nominal density, kg/m^3
  std::string source;    ///< where the density comes from
};

/// The built-in materials table.
const std::vector<Material>& materials();

/// Looks a material up by name (case-insensitive); nullopt when unknown.
std::optional<Material> find_material(const std::string& name);

/// The names of all materials, comma-separated, for error messages.
std::string material_names();

}  // namespace stewie::geometry
