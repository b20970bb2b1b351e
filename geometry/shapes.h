#pragma once
// Simple solids a body can be made of, and their exact unit-density mass properties.
// (CAD parts, from STEP or meshes, arrive later as another alternative of Shape.)

#include <string>
#include <variant>

#include "geometry/mass_properties.h"

namespace stewie::geometry {

/// Solid box centred on its frame origin, edges along the frame axes.
struct Box {
  Eigen::Vector3d size_m;
};
/// Solid circular cylinder centred on its frame origin, along frame axis `axis` (0=x,1=y,2=z).
struct Cylinder {
  double radius_m;
  double length_m;
  int axis = 2;
};
/// Hollow circular cylinder (tube) centred on its frame origin, along frame axis `axis`.
struct Tube {
  double outer_radius_m;
  double inner_radius_m;
  double length_m;
  int axis = 2;
};
/// Solid sphere centred on its frame origin.
struct Sphere {
  double radius_m;
};

using Shape = std::variant<Box, Cylinder, Tube, Sphere>;

/// A short human-readable description, e.g. "cylinder r=42.5 mm l=4 mm (z)".
std::string describe(const Shape& shape);

/// Volume in m^3.
double volume_m3(const Shape& shape);

/// Mass properties at density 1 kg/m^3, in the shape's own frame (centroid at its origin).
MassProperties unit_density_properties(const Shape& shape);

}  // namespace stewie::geometry
