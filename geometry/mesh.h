#pragma once
// Triangle meshes and their exact mass properties.

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "geometry/mass_properties.h"

namespace stewie::geometry {

/// A triangle mesh in metres. Triangles index `vertices`; outward normals follow the
/// right-hand rule (counter-clockwise seen from outside).
struct TriangleMesh {
  std::string name;
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
};

/// Axis-aligned bounding box.
struct Box3 {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
};
Box3 bounding_box(const TriangleMesh& mesh);

/// Volume, centroid and centroidal inertia at unit density of the solid a closed, outward
/// oriented triangle mesh bounds, by the divergence theorem (a sum of signed tetrahedra from
/// a reference point). Exact for the polyhedron up to round-off. The caller checks closure.
MassProperties polyhedron_unit_properties(const TriangleMesh& mesh);

/// The same mesh with every vertex mapped through X (units or pose change).
TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Isometry3d& X);
TriangleMesh scaled(const TriangleMesh& mesh, double factor);

}  // namespace stewie::geometry
