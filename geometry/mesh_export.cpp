#include "geometry/mesh_export.h"

#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>

namespace stewie::geometry {
namespace {
std::ofstream open_out(const std::string& path, bool binary) {
  std::ofstream f(path, binary ? std::ios::binary : std::ios::out);
  if (!f) throw CadError(fmt::format("{}: cannot write the file", path));
  return f;
}
void close_out(std::ofstream& f, const std::string& path) {
  f.close();
  if (!f) throw CadError(fmt::format("{}: writing failed", path));
}
template <typename T>
void put(std::string& buf, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  buf.append(b, sizeof(T));
}
std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned n = (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8 | (unsigned char)in[i + 2];
    out += {k[n >> 18], k[(n >> 12) & 63], k[(n >> 6) & 63], k[n & 63]};
  }
  if (i + 1 == in.size()) {
    const unsigned n = (unsigned char)in[i] << 16;
    out += {k[n >> 18], k[(n >> 12) & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    const unsigned n = (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8;
    out += {k[n >> 18], k[(n >> 12) & 63], k[(n >> 6) & 63], '='};
  }
  return out;
}
}  // namespace

void write_stl(const TriangleMesh& m, const std::string& path, LengthUnit unit) {
  const double s = 1.0 / metres_per(unit);
  std::string buf(80, '\0');
  std::memcpy(buf.data(), m.name.data(), std::min<std::size_t>(m.name.size(), 79));
  put<uint32_t>(buf, static_cast<uint32_t>(m.triangles.size()));
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    for (double v : {n.x(), n.y(), n.z()}) put<float>(buf, static_cast<float>(v));
    for (const auto* p : {&a, &b, &c})
      for (int k = 0; k < 3; ++k) put<float>(buf, static_cast<float>((*p)[k] * s));
    put<uint16_t>(buf, 0);
  }
  std::ofstream f = open_out(path, true);
  f << buf;
  close_out(f, path);
}

void write_obj(const TriangleMesh& m, const std::string& path, LengthUnit unit) {
  const double s = 1.0 / metres_per(unit);
  std::string text = fmt::format("# stewie, units: {}\no {}\n", unit_name(unit), m.name);
  for (const auto& v : m.vertices) text += fmt::format("v {:.9g} {:.9g} {:.9g}\n", v.x() * s, v.y() * s, v.z() * s);
  for (const auto& t : m.triangles) text += fmt::format("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
  std::ofstream f = open_out(path, false);
  f << text;
  close_out(f, path);
}

void write_ply(const TriangleMesh& m, const std::string& path, LengthUnit unit) {
  const double s = 1.0 / metres_per(unit);
  std::string text = fmt::format(
      "ply\nformat ascii 1.0\ncomment stewie {} units: {}\nelement vertex {}\nproperty float x\nproperty float y\n"
      "property float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
      m.name, unit_name(unit), m.vertices.size(), m.triangles.size());
  for (const auto& v : m.vertices) text += fmt::format("{:.9g} {:.9g} {:.9g}\n", v.x() * s, v.y() * s, v.z() * s);
  for (const auto& t : m.triangles) text += fmt::format("3 {} {} {}\n", t[0], t[1], t[2]);
  std::ofstream f = open_out(path, false);
  f << text;
  close_out(f, path);
}

void write_gltf(const std::vector<PlacedMesh>& meshes, const std::string& path) {
  using nlohmann::json;
  std::string buffer;
  json views = json::array(), accessors = json::array(), jmeshes = json::array(), nodes = json::array(),
       materials = json::array();
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    const TriangleMesh& m = *meshes[i].mesh;
    const Box3 box = bounding_box(m);
    const std::size_t pos_offset = buffer.size();
    for (const auto& v : m.vertices)
      for (int k = 0; k < 3; ++k) put<float>(buffer, static_cast<float>(v[k]));
    const std::size_t idx_offset = buffer.size();
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k) put<uint32_t>(buffer, static_cast<uint32_t>(t[k]));
    views.push_back({{"buffer", 0}, {"byteOffset", pos_offset}, {"byteLength", idx_offset - pos_offset}, {"target", 34962}});
    views.push_back({{"buffer", 0}, {"byteOffset", idx_offset}, {"byteLength", buffer.size() - idx_offset}, {"target", 34963}});
    accessors.push_back({{"bufferView", 2 * i}, {"componentType", 5126}, {"count", m.vertices.size()}, {"type", "VEC3"},
                         {"min", {float(box.min.x()), float(box.min.y()), float(box.min.z())}},
                         {"max", {float(box.max.x()), float(box.max.y()), float(box.max.z())}}});
    accessors.push_back({{"bufferView", 2 * i + 1}, {"componentType", 5125}, {"count", 3 * m.triangles.size()}, {"type", "SCALAR"}});
    materials.push_back({{"name", meshes[i].name},
                         {"pbrMetallicRoughness", {{"baseColorFactor", {meshes[i].rgb.x(), meshes[i].rgb.y(), meshes[i].rgb.z(), 1.0}},
                                                   {"metallicFactor", 0.1}, {"roughnessFactor", 0.7}}}});
    jmeshes.push_back({{"name", meshes[i].name},
                       {"primitives", {{{"attributes", {{"POSITION", 2 * i}}}, {"indices", 2 * i + 1}, {"mode", 4}, {"material", i}}}}});
    const Eigen::Matrix4d M = meshes[i].X_WM.matrix();
    json matrix = json::array();
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) matrix.push_back(M(r, c));  // column-major
    nodes.push_back({{"name", meshes[i].name}, {"mesh", i}, {"matrix", matrix}});
  }
  json scene_nodes = json::array();
  for (std::size_t i = 0; i < meshes.size(); ++i) scene_nodes.push_back(i);
  const json doc = {{"asset", {{"version", "2.0"}, {"generator", "stewie"}}},
                    {"scene", 0},
                    {"scenes", {{{"nodes", scene_nodes}}}},
                    {"nodes", nodes},
                    {"meshes", jmeshes},
                    {"materials", materials},
                    {"accessors", accessors},
                    {"bufferViews", views},
                    {"buffers", {{{"byteLength", buffer.size()}, {"uri", "data:application/octet-stream;base64," + base64(buffer)}}}}};
  std::ofstream f = open_out(path, false);
  f << doc.dump();
  close_out(f, path);
}

}  // namespace stewie::geometry
