#pragma once
// Mesh health: is this triangle mesh the boundary of a solid? (CGAL behind a plain interface.)

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "geometry/mesh.h"

namespace stewie::geometry {

/// What kind of fault a FaultLocation is an example of.
enum class FaultKind {
  kBoundaryEdge,     ///< an edge with one triangle (a hole's rim)
  kNonmanifoldEdge,  ///< an edge with more than two triangles
  kMisorientedEdge,  ///< an edge whose two triangles run the same way
  kSelfIntersection, ///< a triangle crossing another
};
/// "boundary_edge", "nonmanifold_edge", "misoriented_edge", "self_intersection".
const char* fault_kind_name(FaultKind kind);

/// Where a fault is (m, in the mesh's frame). Edge faults give the edge itself: `edge` holds
/// its two endpoints and `point` its midpoint; a self-intersection gives its triangle's centroid.
/// `triangle` is the index of a triangle on the fault (for an edge, the first one using it).
struct FaultLocation {
  FaultKind kind = FaultKind::kBoundaryEdge;
  int triangle = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::optional<std::array<Eigen::Vector3d, 2>> edge;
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
  bool outward = false;          ///< enclosing positive volume; only meaningful when outward_defined()
  bool self_intersection_checked = false;  ///< false when the mesh is too broken to test
  std::vector<FaultLocation> faults;       ///< up to 20 examples of each kind, for the user to look at

  /// Inward or outward is defined only for a surface that encloses a volume: closed, manifold
  /// and consistently oriented. Otherwise `outward` is false and means nothing.
  bool outward_defined() const { return closed && manifold && consistently_oriented; }

  /// True when the mesh bounds a solid whose volume and inertia are meaningful.
  bool is_solid() const {
    return closed && manifold && consistently_oriented && outward && degenerate_faces == 0 &&
           self_intersections == 0 && self_intersection_checked;
  }
  /// One line per problem, or empty. A line with an example location ends with it, in mm:
  /// "(e.g. the edge from [x, y, z] to [x, y, z] mm, of triangle 7)" for edge faults,
  /// "(e.g. triangle 7 near [x, y, z] mm)" for the others.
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
