#include "geometry/mesh_export.h"

#include <algorithm>
#include <stdexcept>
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

std::string gltf_document(const std::vector<PlacedMesh>& meshes, const std::vector<GltfAnimation>& animations) {
  using nlohmann::json;
  std::string buffer;
  json views = json::array(), accessors = json::array(), jmeshes = json::array(), nodes = json::array(),
       materials = json::array();
  auto add_view = [&](std::size_t offset, std::size_t length, int target) {
    json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}};
    if (target) v["target"] = target;
    views.push_back(v);
    return views.size() - 1;
  };
  // Each distinct mesh once: its vertices and triangles.
  std::vector<const TriangleMesh*> distinct;
  std::vector<std::size_t> geometry_of(meshes.size());
  std::vector<std::pair<std::size_t, std::size_t>> accessor_of;  // positions, indices
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    const auto it = std::find(distinct.begin(), distinct.end(), meshes[i].mesh);
    if (it != distinct.end()) {
      geometry_of[i] = static_cast<std::size_t>(it - distinct.begin());
      continue;
    }
    geometry_of[i] = distinct.size();
    distinct.push_back(meshes[i].mesh);
    const TriangleMesh& m = *meshes[i].mesh;
    const Box3 box = bounding_box(m);
    const std::size_t pos_offset = buffer.size();
    for (const auto& v : m.vertices)
      for (int k = 0; k < 3; ++k) put<float>(buffer, static_cast<float>(v[k]));
    const std::size_t idx_offset = buffer.size();
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k) put<uint32_t>(buffer, static_cast<uint32_t>(t[k]));
    const std::size_t pv = add_view(pos_offset, idx_offset - pos_offset, 34962);
    const std::size_t iv = add_view(idx_offset, buffer.size() - idx_offset, 34963);
    accessors.push_back({{"bufferView", pv}, {"componentType", 5126}, {"count", m.vertices.size()}, {"type", "VEC3"},
                         {"min", {float(box.min.x()), float(box.min.y()), float(box.min.z())}},
                         {"max", {float(box.max.x()), float(box.max.y()), float(box.max.z())}}});
    accessors.push_back({{"bufferView", iv}, {"componentType", 5125}, {"count", 3 * m.triangles.size()}, {"type", "SCALAR"}});
    accessor_of.push_back({accessors.size() - 2, accessors.size() - 1});
  }
  auto trs = [](const Eigen::Isometry3d& X, json* node) {
    const Eigen::Quaterniond q(X.linear());
    (*node)["translation"] = {X.translation().x(), X.translation().y(), X.translation().z()};
    (*node)["rotation"] = {q.x(), q.y(), q.z(), q.w()};
  };
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    materials.push_back({{"name", meshes[i].name},
                         {"pbrMetallicRoughness", {{"baseColorFactor", {meshes[i].rgb.x(), meshes[i].rgb.y(), meshes[i].rgb.z(), 1.0}},
                                                   {"metallicFactor", 0.1}, {"roughnessFactor", 0.7}}}});
    const auto [pa, ia] = accessor_of[geometry_of[i]];
    json attributes = {{"POSITION", pa}};
    if (!meshes[i].vertex_rgb.empty()) {
      // COLOR_0 multiplies the base colour: white, so the field shows as it is.
      if (meshes[i].vertex_rgb.size() != meshes[i].mesh->vertices.size()) {
        throw std::invalid_argument(meshes[i].name + ": one vertex colour per vertex expected");
      }
      materials.back()["pbrMetallicRoughness"]["baseColorFactor"] = {1.0, 1.0, 1.0, 1.0};
      const std::size_t c_offset = buffer.size();
      for (const auto& c : meshes[i].vertex_rgb)
        for (int k = 0; k < 3; ++k) put<float>(buffer, static_cast<float>(std::clamp(c[k], 0.0, 1.0)));
      accessors.push_back({{"bufferView", add_view(c_offset, buffer.size() - c_offset, 34962)}, {"componentType", 5126},
                           {"count", meshes[i].vertex_rgb.size()}, {"type", "VEC3"}});
      attributes["COLOR_0"] = accessors.size() - 1;
    }
    jmeshes.push_back({{"name", meshes[i].name},
                       {"primitives", {{{"attributes", attributes}, {"indices", ia}, {"mode", 4}, {"material", i}}}}});
    json node = {{"name", meshes[i].name}, {"mesh", i}};
    trs(meshes[i].X_WM, &node);
    nodes.push_back(node);
  }
  // The root: z up (the robot) to y up (glTF): a -90 deg turn about x.
  json root = {{"name", "stewie (z up)"}, {"rotation", {-0.70710678118654752, 0.0, 0.0, 0.70710678118654752}},
               {"children", json::array()}};
  for (std::size_t i = 0; i < meshes.size(); ++i) root["children"].push_back(i);
  nodes.push_back(root);
  json janims = json::array();
  for (const GltfAnimation& a : animations) {
    const std::size_t t_offset = buffer.size();
    float t_max = 0.0f;
    for (double t : a.times_s) put<float>(buffer, static_cast<float>(t)), t_max = std::max(t_max, float(t));
    accessors.push_back({{"bufferView", add_view(t_offset, buffer.size() - t_offset, 0)}, {"componentType", 5126},
                         {"count", a.times_s.size()}, {"type", "SCALAR"}, {"min", {0.0f}}, {"max", {t_max}}});
    const std::size_t time_accessor = accessors.size() - 1;
    json channels = json::array(), samplers = json::array();
    for (std::size_t i = 0; i < meshes.size(); ++i) {
      const std::size_t p_offset = buffer.size();
      for (const auto& key : a.X_WM)
        for (int k = 0; k < 3; ++k) put<float>(buffer, static_cast<float>(key[i].translation()[k]));
      accessors.push_back({{"bufferView", add_view(p_offset, buffer.size() - p_offset, 0)}, {"componentType", 5126},
                           {"count", a.X_WM.size()}, {"type", "VEC3"}});
      const std::size_t r_offset = buffer.size();
      for (const auto& key : a.X_WM) {
        const Eigen::Quaterniond q(key[i].linear());
        for (double v : {q.x(), q.y(), q.z(), q.w()}) put<float>(buffer, static_cast<float>(v));
      }
      accessors.push_back({{"bufferView", add_view(r_offset, buffer.size() - r_offset, 0)}, {"componentType", 5126},
                           {"count", a.X_WM.size()}, {"type", "VEC4"}});
      samplers.push_back({{"input", time_accessor}, {"output", accessors.size() - 2}, {"interpolation", "LINEAR"}});
      samplers.push_back({{"input", time_accessor}, {"output", accessors.size() - 1}, {"interpolation", "LINEAR"}});
      channels.push_back({{"sampler", samplers.size() - 2}, {"target", {{"node", i}, {"path", "translation"}}}});
      channels.push_back({{"sampler", samplers.size() - 1}, {"target", {{"node", i}, {"path", "rotation"}}}});
    }
    janims.push_back({{"name", a.name}, {"channels", channels}, {"samplers", samplers}});
  }
  json doc = {{"asset", {{"version", "2.0"}, {"generator", "stewie"}}},
              {"scene", 0},
              {"scenes", {{{"nodes", {nodes.size() - 1}}}}},
              {"nodes", nodes},
              {"meshes", jmeshes},
              {"materials", materials},
              {"accessors", accessors},
              {"bufferViews", views},
              {"buffers", {{{"byteLength", buffer.size()}, {"uri", "data:application/octet-stream;base64," + base64(buffer)}}}}};
  if (!janims.empty()) doc["animations"] = janims;
  return doc.dump();
}

void write_gltf(const std::vector<PlacedMesh>& meshes, const std::string& path) {
  std::ofstream f = open_out(path, false);
  f << gltf_document(meshes);
  close_out(f, path);
}

}  // namespace stewie::geometry
