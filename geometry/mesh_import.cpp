// The assimp translation unit: mesh files to triangle meshes.
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <filesystem>
#include <fmt/format.h>
#include <map>

#include "geometry/cad_import.h"

namespace stewie::geometry {
namespace {
std::string extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

// STL stores every triangle's corners separately, and assimp splits OBJ and PLY vertices per
// face corner: connectivity is read by merging corners at exactly the same position. The count
// is reported with the part (CadPart::merged_vertices).
int merge_exact_positions(TriangleMesh* m) {
  std::map<std::array<double, 3>, int> index;
  std::vector<Eigen::Vector3d> unique;
  std::vector<int> id(m->vertices.size());
  for (std::size_t i = 0; i < m->vertices.size(); ++i) {
    const auto& v = m->vertices[i];
    const auto [it, inserted] = index.emplace(std::array<double, 3>{v.x(), v.y(), v.z()}, static_cast<int>(unique.size()));
    if (inserted) unique.push_back(v);
    id[i] = it->second;
  }
  for (auto& t : m->triangles)
    for (int& k : t) k = id[k];
  const int merged = static_cast<int>(m->vertices.size() - unique.size());
  m->vertices = std::move(unique);
  return merged;
}

void collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, double scale,
             std::vector<CadPart>* parts) {
  const aiMatrix4x4 X = parent * node->mTransformation;
  for (unsigned k = 0; k < node->mNumMeshes; ++k) {
    const aiMesh* m = scene->mMeshes[node->mMeshes[k]];
    CadPart part;
    part.name = m->mName.length ? m->mName.C_Str() : node->mName.C_Str();
    if (part.name.empty()) part.name = fmt::format("mesh{}", parts->size());
    part.mesh.name = part.name;
    for (unsigned i = 0; i < m->mNumVertices; ++i) {
      const aiVector3D p = X * m->mVertices[i];
      part.mesh.vertices.emplace_back(p.x * scale, p.y * scale, p.z * scale);
    }
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines: not part of a surface
      part.mesh.triangles.push_back({static_cast<int>(face.mIndices[0]), static_cast<int>(face.mIndices[1]),
                                     static_cast<int>(face.mIndices[2])});
    }
    if (!part.mesh.triangles.empty()) parts->push_back(std::move(part));
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) collect(scene, node->mChildren[c], X, scale, parts);
}
}  // namespace

double metres_per(LengthUnit u) {
  switch (u) {
    case LengthUnit::kMetre: return 1.0;
    case LengthUnit::kInch: return 0.0254;
    default: return 1e-3;
  }
}

const char* unit_name(LengthUnit u) {
  switch (u) {
    case LengthUnit::kMetre: return "m";
    case LengthUnit::kInch: return "in";
    default: return "mm";
  }
}

std::optional<LengthUnit> parse_unit(const std::string& s) {
  if (s == "mm") return LengthUnit::kMillimetre;
  if (s == "m") return LengthUnit::kMetre;
  if (s == "in") return LengthUnit::kInch;
  return std::nullopt;
}

CadFile read_mesh_file(const std::string& path, LengthUnit units_if_unstated) {
  if (!std::filesystem::exists(path)) throw CadError(fmt::format("{}: no such file", path));
  if (std::filesystem::file_size(path) == 0) throw CadError(fmt::format("{}: the file is empty", path));
  const std::string ext = extension(path);
  CadFile out;
  out.file = path;
  out.format = ext == ".stl" ? "STL" : ext == ".obj" ? "OBJ" : ext == ".ply" ? "PLY" : ext == ".off" ? "OFF"
             : (ext == ".gltf" || ext == ".glb") ? "glTF" : ext == ".3mf" ? "3MF" : ext.substr(ext.empty() ? 0 : 1);
  // Units: glTF 2.0 is metres by specification; 3MF's default unit is the millimetre.
  if (out.format == "glTF") {
    out.units = LengthUnit::kMetre;
    out.units_from_file = true;
  } else if (out.format == "3MF") {
    out.units = LengthUnit::kMillimetre;
    out.units_from_file = true;
  } else {
    out.units = units_if_unstated;
  }
  Assimp::Importer importer;
  const unsigned flags = aiProcess_Triangulate | aiProcess_ValidateDataStructure;
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(path, flags);
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
    throw CadError(fmt::format("{}: cannot read the mesh: {}", path, importer.GetErrorString()));
  }
  collect(scene, scene->mRootNode, aiMatrix4x4(), metres_per(out.units), &out.parts);
  for (auto& p : out.parts) p.merged_vertices = merge_exact_positions(&p.mesh);
  if (out.parts.empty()) throw CadError(fmt::format("{}: the file holds no triangles", path));
  return out;
}

CadFile read_cad(const std::string& path, LengthUnit units_if_unstated, const Tessellation& tol) {
  const std::string ext = extension(path);
  if (ext == ".step" || ext == ".stp") return read_step(path, tol);
  return read_mesh_file(path, units_if_unstated);
}

}  // namespace stewie::geometry
