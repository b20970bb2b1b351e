#pragma once
// A part's solid as second-order tetrahedra (C3D10) for finite elements, meshed by Gmsh from
// the part's OpenCASCADE solid: the STEP product's own B-rep, the analytic shape built in
// Gmsh's OpenCASCADE kernel, or a closed triangle mesh turned back into a volume. Gmsh stays in
// geometry/tet_mesh.cpp behind this plain interface.

#include <Eigen/Core>
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "geometry/shapes.h"

namespace stewie::geometry {

/// A part that cannot be meshed: the message names the part, the shape and the reason.
class MeshingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where the mesh is made finer: within `radius_m` of `p_S` (shape frame) the element size is
/// `size_m`, growing linearly to the global size over a further `radius_m`.
struct Refinement {
  Eigen::Vector3d p_S = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
  double size_m = 0.0;
};

struct TetMeshOptions {
  double size_m = 2e-3;                 ///< the global element size
  std::vector<Refinement> refinements;  ///< finer near these points (joint holes)
};

/// Ten-node tetrahedra, nodes in CalculiX's (Abaqus's) C3D10 order: corners 0-3, then the
/// midside nodes of edges 0-1, 1-2, 2-0, 0-3, 1-3, 2-3 (0-based).
struct TetMesh {
  std::vector<Eigen::Vector3d> nodes_S_m;  ///< shape frame, metres
  std::vector<std::array<int, 10>> tets;   ///< node indices
  /// The boundary as six-node triangles (corners 0-2, then the midsides of 0-1, 1-2, 2-0),
  /// each with the tag of the B-rep face it lies on (`face_of`), wound outward (counter-clockwise
  /// seen from outside).
  std::vector<std::array<int, 6>> boundary;
  std::vector<int> face_of;
  /// Element quality, the radius ratio 3 r_in / R_circ of each tetrahedron's corners (1 for a
  /// regular tetrahedron, 0 for a flat one): the smallest and the mean.
  double quality_min = 0.0;
  double quality_mean = 0.0;
  double volume_m3 = 0.0;      ///< the elements' summed (straight-sided) volume
  double mesh_seconds = 0.0;   ///< Gmsh's time
  std::string source;          ///< what was meshed: "STEP product", "analytic box", ...

  int corner_nodes() const;    ///< how many nodes are element corners
};

/// Meshes `shape` (in its own frame, metres). A MeshShape from a STEP file is meshed from the
/// file's B-rep of its product; one from a mesh file from its closed triangles. Gmsh is not
/// reentrant: calls are serialised. Throws MeshingError.
TetMesh mesh_solid(const Shape& shape, const TetMeshOptions& options);

/// A test solid: a plate `length_m` (x) by `width_m` (y) by `thickness_m` (z), centred on the
/// origin, with a through hole of `hole_diameter_m` along z at its centre. For checks against
/// stress concentration factors; not a part's shape. Throws MeshingError.
TetMesh mesh_plate_with_hole(double length_m, double width_m, double thickness_m, double hole_diameter_m,
                             const TetMeshOptions& options);

/// The radius ratio 3 r_in / R_circ of a tetrahedron (1 regular, 0 degenerate).
double radius_ratio(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                    const Eigen::Vector3d& d);

}  // namespace stewie::geometry
