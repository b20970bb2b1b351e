#pragma once
// Mesh health: is this triangle mesh the boundary of a solid? (CGAL behind a plain interface.)

#include <string>
#include <vector>

#include "geometry/mesh.h"

namespace stewie::geometry {

/// Where a fault is: a triangle index and its centroid (m, in the mesh's frame).
struct FaultLocation {
  int triangle = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

struct MeshHealth {
  int vertices = 0;
  int triangles = 0;
  int duplicate_vertices = 0;    ///< vertices at the same position as an earlier one
  int boundary_edges = 0;        ///< edges with one triangle (holes)
  int nonmanifold_edges = 0;     ///< edges with more than two triangles
  int misoriented_edges = 0;     ///< edges whose two triangles run the same way
  int degenerate_faces = 0;      ///< zero-area triangles
  int self_intersections = 0;    ///< pairs of triangles that cross
  bool closed = false;           ///< no boundary edge (after merging duplicate vertices)
  bool manifold = false;         ///< every edge has at most two triangles
  bool consistently_oriented = false;
  bool outward = false;          ///< closed, consistent and enclosing positive volume
  bool self_intersection_checked = false;  ///< false when the mesh is too broken to test
  std::vector<FaultLocation> faults;       ///< up to 20 examples, for the user to look at

  /// True when the mesh bounds a solid whose volume and inertia are meaningful.
  bool is_solid() const {
    return closed && manifold && consistently_oriented && outward && degenerate_faces == 0 &&
           self_intersections == 0 && self_intersection_checked;
  }
  /// One line per problem ("3 boundary edges (open mesh), e.g. near (x, y, z) mm"), or empty.
  std::vector<std::string> problems() const;
};

/// Checks a mesh. Vertices closer than 1e-12 m (after the units are applied) count as the same.
/// Cost: O(n log n) for the topology, plus CGAL's self-intersection test.
MeshHealth check_mesh(const TriangleMesh& mesh);

/// The safe repairs: merge duplicate vertices, orient every triangle consistently, turn the
/// whole surface outward. Each action taken is listed; nothing else is changed. A mesh with
/// holes or self-intersections stays broken (and check_mesh says so).
struct RepairResult {
  TriangleMesh mesh;
  std::vector<std::string> actions;
};
RepairResult repair_mesh(const TriangleMesh& mesh);

}  // namespace stewie::geometry
