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
  const TriangleMesh* mesh;       ///< in its own frame
  Eigen::Isometry3d X_WM;         ///< where it is placed
  Eigen::Vector3d rgb = {0.7, 0.7, 0.75};
};
/// A self-contained .gltf (buffers embedded as base64), one node per placed mesh.
void write_gltf(const std::vector<PlacedMesh>& meshes, const std::string& path);

}  // namespace stewie::geometry
