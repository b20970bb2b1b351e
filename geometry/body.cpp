#include "geometry/body.h"

namespace stewie::geometry {

double part_geometric_mass_kg(const Part& part) {
  return volume_m3(part.shape) * part.density_kgpm3;
}

MassProperties part_mass_properties(const Part& part) {
  const MassProperties unit = unit_density_properties(part.shape);
  const double density = part.declared_mass_kg ? *part.declared_mass_kg / unit.mass_kg
                                               : part.density_kgpm3;
  return reexpress(scaled(unit, density), part.X_BS);
}

MassProperties body_mass_properties(const Body& body) {
  std::vector<MassProperties> parts;
  parts.reserve(body.parts.size());
  for (const auto& p : body.parts) parts.push_back(part_mass_properties(p));
  return combine(parts);
}

}  // namespace stewie::geometry
