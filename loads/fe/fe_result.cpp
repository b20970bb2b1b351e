#include "loads/fe/fe_result.h"

#include <fmt/format.h>

#include <limits>
#include <map>
#include <set>

#include "geometry/units.h"

namespace stewie::loads::fe {

MeshInfo MeshInfo::of(const geometry::TetMesh& mesh, const MeshSpec& spec) {
  MeshInfo m;
  m.source = mesh.source;
  m.nodes = static_cast<int>(mesh.nodes_S_m.size());
  m.elements = static_cast<int>(mesh.tets.size());
  m.size_m = spec.size_m;
  m.joint_size_m = spec.size_m * spec.hole_size_factor;
  m.quality_min = mesh.quality_min;
  m.quality_mean = mesh.quality_mean;
  m.volume_m3 = mesh.volume_m3;
  m.mesh_seconds = mesh.mesh_seconds;
  return m;
}

Location locate(const PartModel& model, int node) {
  Location l;
  l.p_S_m = model.mesh.nodes_S_m.at(node);
  double nearest = std::numeric_limits<double>::infinity();
  std::string seat;
  for (const Seat& s : model.seats) {
    for (int n : s.nodes) {
      const double d = (model.mesh.nodes_S_m[n] - l.p_S_m).norm();
      if (d < nearest) nearest = d, seat = s.name;
    }
  }
  l.distance_m = nearest;
  // Within one joint-size element of a seat's node: at that seat.
  const double near = 1.5 * model.spec.size_m * model.spec.hole_size_factor;
  // On an edge: the node lies on two or more of the B-rep's faces.
  std::set<int> faces;
  bool surface = false;
  for (std::size_t t = 0; t < model.mesh.boundary.size(); ++t) {
    for (int k : model.mesh.boundary[t]) {
      if (k == node) faces.insert(model.mesh.face_of[t]), surface = true;
    }
  }
  const char* where = faces.size() >= 2 ? "edge" : surface ? "surface" : "interior";
  l.feature = nearest <= near ? fmt::format("{} seat", seat)
                              : fmt::format("{}, {:.1f} mm from the {} seat", where, units::m_to_mm(nearest), seat);
  return l;
}

Surface Surface::of(const geometry::TetMesh& mesh) {
  Surface s;
  std::map<int, int> vertex;
  for (const auto& t : mesh.boundary) {
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      auto [it, fresh] = vertex.emplace(t[k], static_cast<int>(s.vertices_S_m.size()));
      if (fresh) s.vertices_S_m.push_back(mesh.nodes_S_m[t[k]]), s.node_of.push_back(t[k]);
      tri[k] = it->second;
    }
    s.triangles.push_back(tri);
  }
  return s;
}

}  // namespace stewie::loads::fe
