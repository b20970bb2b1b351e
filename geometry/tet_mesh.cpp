// The Gmsh translation unit: a part's solid to ten-node tetrahedra.
#include "geometry/tet_mesh.h"

#include <gmsh.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <algorithm>
#include <functional>
#include <map>
#include <mutex>

#include "geometry/cad_import.h"
#include "geometry/mesh_export.h"
#include "geometry/units.h"

namespace stewie::geometry {
namespace {

// Gmsh works in the solid's own units: OpenCASCADE's millimetres. Nodes come back in metres.
constexpr double kMetresPerGmshUnit = units::mm_to_m(1.0);
double to_gmsh(double m) { return units::m_to_mm(m); }

// Gmsh's type-11 element (10-node tetrahedron) numbers its last two midside nodes on edges 2-3
// and 1-3; C3D10 wants 1-3, then 2-3 (TOOLCHAIN.md).
constexpr std::array<int, 10> kGmshToC3D10 = {0, 1, 2, 3, 4, 5, 6, 7, 9, 8};
// The 6-node triangle (type 9): corners, then the midsides of 0-1, 1-2, 2-0, as we keep them.
constexpr int kTet10 = 11;
constexpr int kTri6 = 9;
// What mesh_solid says it meshed for a mesh file's part (its volume is built in Gmsh's own
// kernel, not OpenCASCADE's).
constexpr const char* kFromClosedMesh = "closed triangle mesh";

// A private folder for the files Gmsh reads (a B-rep, an STL), under TMPDIR, removed on exit.
class ScratchFolder {
 public:
  ScratchFolder() {
    std::string pattern = (std::filesystem::temp_directory_path() / "stewie-mesh-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) throw MeshingError("cannot make a temporary folder for the mesher");
    path_ = pattern;
  }
  ~ScratchFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// Gmsh's global state for one model, finalised whatever happens.
class GmshSession {
 public:
  GmshSession() {
    gmsh::initialize();
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.NumThreads", 1);
    gmsh::model::add("part");
  }
  ~GmshSession() { gmsh::finalize(); }
};

// Builds the part's volume in Gmsh's model; returns what it meshed.
struct AddSolid {
  const ScratchFolder& scratch;
  std::string operator()(const Box& b) const {
    const Eigen::Vector3d s = b.size_m * units::m_to_mm(1.0);
    gmsh::model::occ::addBox(-s.x() / 2, -s.y() / 2, -s.z() / 2, s.x(), s.y(), s.z());
    return "analytic box";
  }
  static int cylinder(double r_m, double l_m, int axis) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d[axis] = to_gmsh(l_m);
    const Eigen::Vector3d o = -d / 2;
    return gmsh::model::occ::addCylinder(o.x(), o.y(), o.z(), d.x(), d.y(), d.z(), to_gmsh(r_m));
  }
  std::string operator()(const Cylinder& c) const {
    cylinder(c.radius_m, c.length_m, c.axis);
    return "analytic cylinder";
  }
  std::string operator()(const Tube& t) const {
    const int outer = cylinder(t.outer_radius_m, t.length_m, t.axis);
    const int inner = cylinder(t.inner_radius_m, t.length_m, t.axis);
    gmsh::vectorpair out;
    std::vector<gmsh::vectorpair> map;
    gmsh::model::occ::cut({{3, outer}}, {{3, inner}}, out, map);
    return "analytic tube";
  }
  std::string operator()(const Sphere& s) const {
    gmsh::model::occ::addSphere(0, 0, 0, to_gmsh(s.radius_m));
    return "analytic sphere";
  }
  std::string operator()(const MeshShape& m) const {
    if (!m.step_path.empty()) {
      const std::string brep = scratch.file("part.brep");
      write_step_product_brep(m.step_path, m.step_product, brep);
      gmsh::vectorpair out;
      gmsh::model::occ::importShapes(brep, out, true);
      bool volume = false;
      for (const auto& dt : out) volume = volume || dt.first == 3;
      if (!volume) throw MeshingError(fmt::format("{}: the STEP product has no solid to mesh", m.source));
      return "STEP product's B-rep";
    }
    // A mesh file's part: its closed triangles become the boundary as they are, and Gmsh fills
    // the volume (the element size then follows the file's triangles).
    const std::string stl = scratch.file("part.stl");
    write_stl(*m.mesh, stl, LengthUnit::kMillimetre);
    gmsh::merge(stl);
    gmsh::model::mesh::classifySurfaces(units::deg_to_rad(40.0), true, false, units::kPi);
    gmsh::model::mesh::createGeometry();
    gmsh::vectorpair surfaces;
    gmsh::model::getEntities(surfaces, 2);
    std::vector<int> tags;
    for (const auto& s : surfaces) tags.push_back(s.second);
    const int loop = gmsh::model::geo::addSurfaceLoop(tags);
    gmsh::model::geo::addVolume({loop});
    gmsh::model::geo::synchronize();
    return kFromClosedMesh;
  }
};

}  // namespace

int TetMesh::corner_nodes() const {
  std::vector<char> corner(nodes_S_m.size(), 0);
  for (const auto& t : tets)
    for (int k = 0; k < 4; ++k) corner[t[k]] = 1;
  int n = 0;
  for (char c : corner) n += c;
  return n;
}

double radius_ratio(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                    const Eigen::Vector3d& d) {
  const Eigen::Vector3d u = b - a, v = c - a, w = d - a;
  const double six_v = std::abs(u.dot(v.cross(w)));
  const double area = 0.5 * ((b - a).cross(c - a).norm() + (b - a).cross(d - a).norm() + (c - a).cross(d - a).norm() +
                             (c - b).cross(d - b).norm());
  if (six_v <= 0.0 || area <= 0.0) return 0.0;
  const double r_in = 0.5 * six_v / area;  // 3 V / A
  // Circumcentre: |x - a|^2 = |x - b|^2 = ... gives a 3 x 3 linear system.
  Eigen::Matrix3d A;
  A.row(0) = 2 * u;
  A.row(1) = 2 * v;
  A.row(2) = 2 * w;
  const Eigen::Vector3d rhs(u.squaredNorm(), v.squaredNorm(), w.squaredNorm());
  const double R = A.fullPivLu().solve(rhs).norm();
  return R > 0 ? 3.0 * r_in / R : 0.0;
}

namespace {

// Meshes the solid that `add_solid` builds in Gmsh's (empty) model and returns it as C3D10;
// `add_solid` returns what it built (TetMesh::source), `what` names the solid in messages.
TetMesh mesh_built_solid(const std::function<std::string(const ScratchFolder&)>& add_solid, const std::string& what,
                         const TetMeshOptions& options) {
  if (!(options.size_m > 0) || !std::isfinite(options.size_m)) {
    throw MeshingError(fmt::format("the element size must be a positive length, got {} m", options.size_m));
  }
  static std::mutex gmsh_mutex;  // Gmsh keeps one global model
  const std::lock_guard<std::mutex> lock(gmsh_mutex);
  const auto t0 = std::chrono::steady_clock::now();
  const ScratchFolder scratch;
  TetMesh out;
  try {
    GmshSession session;
    out.source = add_solid(scratch);
    // A solid built in the OpenCASCADE kernel reaches the model here (a mesh file's volume was
    // built in Gmsh's own kernel, already synchronised).
    if (out.source != kFromClosedMesh) gmsh::model::occ::synchronize();

    // Sizes: the global size, finer in a ball around each refinement point.
    const double h = to_gmsh(options.size_m);
    gmsh::option::setNumber("Mesh.MeshSizeMax", h);
    gmsh::option::setNumber("Mesh.MeshSizeMin", 0.0);
    gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
    gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
    gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 12);  // 12 elements around a full circle
    std::vector<double> fields;
    for (const Refinement& r : options.refinements) {
      if (!(r.size_m > 0) || !(r.radius_m > 0)) continue;
      const int f = gmsh::model::mesh::field::add("Ball");
      gmsh::model::mesh::field::setNumber(f, "Radius", to_gmsh(r.radius_m));
      gmsh::model::mesh::field::setNumber(f, "Thickness", to_gmsh(r.radius_m));
      gmsh::model::mesh::field::setNumber(f, "VIn", to_gmsh(r.size_m));
      gmsh::model::mesh::field::setNumber(f, "VOut", h);
      gmsh::model::mesh::field::setNumber(f, "XCenter", to_gmsh(r.p_S.x()));
      gmsh::model::mesh::field::setNumber(f, "YCenter", to_gmsh(r.p_S.y()));
      gmsh::model::mesh::field::setNumber(f, "ZCenter", to_gmsh(r.p_S.z()));
      fields.push_back(f);
    }
    if (!fields.empty()) {
      const int m = gmsh::model::mesh::field::add("Min");
      gmsh::model::mesh::field::setNumbers(m, "FieldsList", fields);
      gmsh::model::mesh::field::setAsBackgroundMesh(m);
    }
    gmsh::option::setNumber("Mesh.ElementOrder", 2);
    gmsh::option::setNumber("Mesh.Optimize", 1);
    gmsh::model::mesh::generate(3);

    // Nodes of the tetrahedra only (Gmsh also keeps nodes of points and curves that no
    // element uses), renumbered from 0.
    std::vector<std::size_t> tet_tags, tet_nodes;
    gmsh::model::mesh::getElementsByType(kTet10, tet_tags, tet_nodes);
    if (tet_tags.empty()) throw MeshingError("Gmsh made no tetrahedra (is the solid closed?)");
    std::vector<std::size_t> node_tags;
    std::vector<double> coords, params;
    gmsh::model::mesh::getNodes(node_tags, coords, params, -1, -1, true, false);
    std::map<std::size_t, Eigen::Vector3d> position;
    for (std::size_t i = 0; i < node_tags.size(); ++i) {
      position[node_tags[i]] = Eigen::Vector3d(coords[3 * i], coords[3 * i + 1], coords[3 * i + 2]) * kMetresPerGmshUnit;
    }
    std::map<std::size_t, int> index;
    auto index_of = [&](std::size_t tag) {
      auto [it, fresh] = index.emplace(tag, static_cast<int>(out.nodes_S_m.size()));
      if (fresh) out.nodes_S_m.push_back(position.at(tag));
      return it->second;
    };
    out.tets.resize(tet_tags.size());
    for (std::size_t e = 0; e < tet_tags.size(); ++e) {
      for (int k = 0; k < 10; ++k) out.tets[e][kGmshToC3D10[k]] = index_of(tet_nodes[10 * e + k]);
    }
    // The boundary, face by face.
    gmsh::vectorpair faces;
    gmsh::model::getEntities(faces, 2);
    for (const auto& [dim, tag] : faces) {
      std::vector<std::size_t> tri_tags, tri_nodes;
      gmsh::model::mesh::getElementsByType(kTri6, tri_tags, tri_nodes, tag);
      for (std::size_t e = 0; e < tri_tags.size(); ++e) {
        std::array<int, 6> t{};
        bool known = true;
        for (int k = 0; k < 6; ++k) {
          auto it = index.find(tri_nodes[6 * e + k]);
          if (it == index.end()) known = false;
          else t[k] = it->second;
        }
        if (!known) continue;  // a face of no tetrahedron (an internal sheet)
        out.boundary.push_back(t);
        out.face_of.push_back(tag);
      }
    }
  } catch (const MeshingError&) {
    throw;
  } catch (const CadError& e) {
    throw MeshingError(e.what());
  } catch (const std::exception& e) {
    throw MeshingError(fmt::format("Gmsh failed on the {}: {}", what, e.what()));
  } catch (...) {
    throw MeshingError(fmt::format("Gmsh failed on the {}", what));
  }

  // The boundary's triangles turned outward: away from the fourth corner of their element.
  {
    std::map<std::array<int, 3>, int> opposite;  // a tetrahedron's face (sorted corners) -> its fourth corner
    for (const auto& t : out.tets) {
      for (int k = 0; k < 4; ++k) {
        std::array<int, 3> f{};
        for (int j = 0, n = 0; j < 4; ++j)
          if (j != k) f[n++] = t[j];
        std::sort(f.begin(), f.end());
        opposite[f] = t[k];
      }
    }
    const auto& x = out.nodes_S_m;
    for (auto& b : out.boundary) {
      std::array<int, 3> f = {b[0], b[1], b[2]};
      std::sort(f.begin(), f.end());
      const auto it = opposite.find(f);
      if (it == opposite.end()) continue;
      const Eigen::Vector3d n = (x[b[1]] - x[b[0]]).cross(x[b[2]] - x[b[0]]);
      if (n.dot(x[it->second] - x[b[0]]) > 0) {
        std::swap(b[1], b[2]);  // corners 1 and 2, and with them the midsides of 0-1 and 2-0
        std::swap(b[3], b[5]);
      }
    }
  }

  // Orientation, quality and volume of every element from its corners. A midside node away
  // from its edge's middle by more than the edge is a numbering fault, not a curved edge.
  static constexpr int kEdge[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
  double quality_sum = 0.0;
  out.quality_min = 1.0;
  for (auto& t : out.tets) {
    const auto& p = out.nodes_S_m;
    double six_v = (p[t[1]] - p[t[0]]).dot((p[t[2]] - p[t[0]]).cross(p[t[3]] - p[t[0]]));
    if (six_v < 0) {  // mirror it: swap corners 1 and 2 with their edges
      std::swap(t[1], t[2]);
      std::swap(t[4], t[6]);  // 0-1 <-> 2-0 ... 0-2
      std::swap(t[8], t[9]);  // 1-3 <-> 2-3
      six_v = -six_v;
    }
    for (int k = 0; k < 6; ++k) {
      const Eigen::Vector3d a = p[t[kEdge[k][0]]], b = p[t[kEdge[k][1]]];
      if ((p[t[4 + k]] - 0.5 * (a + b)).norm() > 0.5 * (b - a).norm()) {
        throw MeshingError("Gmsh's ten-node tetrahedra are not numbered as expected (midside node off its edge)");
      }
    }
    const double q = radius_ratio(p[t[0]], p[t[1]], p[t[2]], p[t[3]]);
    out.quality_min = std::min(out.quality_min, q);
    quality_sum += q;
    out.volume_m3 += six_v / 6.0;
  }
  out.quality_mean = quality_sum / static_cast<double>(out.tets.size());
  out.mesh_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace

TetMesh mesh_solid(const Shape& shape, const TetMeshOptions& options) {
  return mesh_built_solid([&](const ScratchFolder& scratch) { return std::visit(AddSolid{scratch}, shape); },
                          describe(shape), options);
}

TetMesh mesh_plate_with_hole(double length_m, double width_m, double thickness_m, double hole_diameter_m,
                             const TetMeshOptions& options) {
  const std::string what = fmt::format("plate {} x {} x {} mm with a {} mm hole", units::m_to_mm(length_m),
                                       units::m_to_mm(width_m), units::m_to_mm(thickness_m),
                                       units::m_to_mm(hole_diameter_m));
  for (double v : {length_m, width_m, thickness_m, hole_diameter_m}) {
    if (!(v > 0) || !std::isfinite(v)) throw MeshingError(fmt::format("{}: every length must be positive", what));
  }
  if (!(hole_diameter_m < width_m) || !(hole_diameter_m < length_m)) {
    throw MeshingError(fmt::format("{}: the hole must be narrower than the plate", what));
  }
  auto add = [&](const ScratchFolder&) {
    const double L = to_gmsh(length_m), W = to_gmsh(width_m), t = to_gmsh(thickness_m);
    const int plate = gmsh::model::occ::addBox(-L / 2, -W / 2, -t / 2, L, W, t);
    const int hole = gmsh::model::occ::addCylinder(0, 0, -t / 2, 0, 0, t, to_gmsh(hole_diameter_m) / 2);
    gmsh::vectorpair out;
    std::vector<gmsh::vectorpair> map;
    gmsh::model::occ::cut({{3, plate}}, {{3, hole}}, out, map);
    return std::string("analytic plate with a hole");
  };
  return mesh_built_solid(add, what, options);
}

}  // namespace stewie::geometry
