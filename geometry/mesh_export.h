#pragma once
// Writing triangle meshes: STL (binary), OBJ and PLY (ASCII) for one part, glTF 2.0 for a
// placed assembly that any viewer opens. Lengths are written in `unit` (glTF: always metres).

#include <string>
#include <vector>

#include "geometry/cad_import.h"

namespace stewie::geometry {

void write_stl(const TriangleMesh& mesh, const std::string& path, LengthUnit unit);
void write_obj(const TriangleMesh& mesh, const std::string& path, LengthUnit unit);
void write_ply(const TriangleMesh& mesh, const std::string& path, LengthUnit unit);

struct PlacedMesh {
  std::string name;
  const TriangleMesh* mesh;       ///< in its own frame; placed meshes may share one
  Eigen::Isometry3d X_WM;         ///< where it is placed
  Eigen::Vector3d rgb = {0.7, 0.7, 0.75};
  /// Colours per vertex (glTF COLOR_0, 0-1), e.g. a stress field; empty: `rgb` alone.
  std::vector<Eigen::Vector3d> vertex_rgb;
};

/// An animation of the placed meshes: at each key time, every mesh's pose (rigid motions only).
struct GltfAnimation {
  std::string name;
  std::vector<double> times_s;
  std::vector<std::vector<Eigen::Isometry3d>> X_WM;  ///< [key][mesh]
};

/// A self-contained glTF 2.0 document (buffers embedded as base64), one node per placed mesh,
/// each distinct mesh stored once, under a root node that turns the robot's z-up world into
/// glTF's y-up (so a viewer shows it standing). Animations drive the nodes' translation and
/// rotation, looping in any viewer that plays glTF animations.
std::string gltf_document(const std::vector<PlacedMesh>& meshes, const std::vector<GltfAnimation>& animations = {});
/// The same, written to a file.
void write_gltf(const std::vector<PlacedMesh>& meshes, const std::string& path);

}  // namespace stewie::geometry
