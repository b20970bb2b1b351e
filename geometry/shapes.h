#pragma once
// What a body can be made of: simple solids, or a closed triangle mesh from CAD (a STEP
// product or a mesh file), with their unit-density mass properties.

#include <memory>
#include <string>
#include <variant>

#include "geometry/mass_properties.h"
#include "geometry/mesh.h"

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

/// A closed triangle mesh read from a CAD file, already checked to bound a solid. Its
/// unit-density properties are computed once, when it is read.
struct MeshShape {
  std::shared_ptr<const TriangleMesh> mesh;  ///< in the shape frame, metres
  MassProperties unit_properties;            ///< polyhedron_unit_properties(*mesh)
  std::string source;                        ///< "file.step#product" or "file.stl"
  /// Where its exact solid is, for finite elements (geometry/tet_mesh.h): the STEP file (a path
  /// that opens from the working directory) and its product. Empty for a mesh file's part.
  std::string step_path;
  std::string step_product;
};

using Shape = std::variant<Box, Cylinder, Tube, Sphere, MeshShape>;

/// A short human-readable description, e.g. "cylinder r=42.5 mm l=4 mm (z)".
std::string describe(const Shape& shape);

/// Volume in m^3.
double volume_m3(const Shape& shape);

/// Mass properties at density 1 kg/m^3, in the shape's own frame (the simple solids have their
/// centroid at the origin; a mesh wherever its geometry puts it).
MassProperties unit_density_properties(const Shape& shape);

/// A triangle mesh of the shape's surface in its own frame: the mesh itself for MeshShape; for
/// the simple solids `segments` facets around each circle (for clearance and viewing only,
/// never for mass properties, which are exact).
TriangleMesh tessellate(const Shape& shape, int segments = 48);

}  // namespace stewie::geometry
