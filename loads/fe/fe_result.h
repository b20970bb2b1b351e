#pragma once
// What the two FE case kinds (fe_static, fe_modal) report alike: the mesh's figures, where a
// peak is, and the part's surface with a nodal field on it (the report's pictures and glTF).

#include <Eigen/Core>
#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "geometry/tet_mesh.h"
#include "loads/analysis.h"
#include "loads/archive.h"
#include "loads/fe/part_model.h"

namespace stewie::loads::fe {

struct MeshInfo {
  std::string source;  ///< what was meshed ("STEP product's B-rep", "analytic box", ...)
  int nodes = 0, elements = 0;
  double size_m = 0.0, joint_size_m = 0.0;
  double quality_min = 0.0, quality_mean = 0.0;  ///< radius ratio (1: regular)
  double volume_m3 = 0.0;
  double mesh_seconds = 0.0;
  static MeshInfo of(const geometry::TetMesh& mesh, const MeshSpec& spec);
};
template <class A>
void io(A& a, MeshInfo& x) {
  fields(a, x.source, x.nodes, x.elements, x.size_m, x.joint_size_m, x.quality_min, x.quality_mean, x.volume_m3,
         x.mesh_seconds);
}

/// Figures from elsewhere to set beside the answer (the paper's Ansys results, a test), as a
/// study file gives them; NaN or empty where none.
struct Reference {
  std::string source;
  double max_von_mises_Pa = std::numeric_limits<double>::quiet_NaN();
  double max_displacement_m = std::numeric_limits<double>::quiet_NaN();
  double first_frequency_Hz = std::numeric_limits<double>::quiet_NaN();
};

/// A point of the part and the feature nearest it: a seat ("leg1.ball seat", within 1.5 of the
/// seats' element sizes of one of its nodes), else an edge (a node on two faces of the B-rep),
/// the surface or the interior, with its distance from the nearest seat.
struct Location {
  Eigen::Vector3d p_S_m = Eigen::Vector3d::Zero();
  std::string feature;
  double distance_m = 0.0;  ///< to the nearest seat's joint point
};
template <class A>
void io(A& a, Location& x) {
  fields(a, x.p_S_m, x.feature, x.distance_m);
}
Location locate(const PartModel& model, int node);

/// The part's surface (corner nodes of its boundary triangles), for pictures.
struct Surface {
  std::vector<Eigen::Vector3d> vertices_S_m;
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> node_of;  ///< each vertex's node in the mesh
  static Surface of(const geometry::TetMesh& mesh);
};
template <class A>
void io(A& a, Surface& x) {
  fields(a, x.vertices_S_m, x.triangles, x.node_of);
}

/// An FE case's outcome that could not be evaluated: the verdict, and the error naming its case.
template <class O>
std::unique_ptr<Outcome> failed(std::unique_ptr<O> out, const std::string& why) {
  out->verdict = Verdict::kError;
  out->error = out->name + ": " + why;
  out->headline = out->error;
  return out;
}

}  // namespace stewie::loads::fe
