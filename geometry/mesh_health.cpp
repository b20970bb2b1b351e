// The CGAL translation unit for mesh checks and repairs.
#include "geometry/mesh_health.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/shape_predicates.h>
#include <CGAL/Surface_mesh.h>
#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "geometry/units.h"

namespace stewie::geometry {
namespace {
namespace PMP = CGAL::Polygon_mesh_processing;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
constexpr std::size_t kMaxFaultExamples = 20;

struct Soup {
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
};

Soup to_soup(const TriangleMesh& m) {
  Soup s;
  for (const auto& v : m.vertices) s.points.emplace_back(v.x(), v.y(), v.z());
  for (const auto& t : m.triangles) s.polygons.push_back({std::size_t(t[0]), std::size_t(t[1]), std::size_t(t[2])});
  return s;
}

TriangleMesh from_soup(const Soup& s, const std::string& name) {
  TriangleMesh m;
  m.name = name;
  for (const auto& p : s.points) m.vertices.emplace_back(p.x(), p.y(), p.z());
  for (const auto& poly : s.polygons) m.triangles.push_back({int(poly[0]), int(poly[1]), int(poly[2])});
  return m;
}

Eigen::Vector3d centroid(const TriangleMesh& m, int t) {
  const auto& tri = m.triangles[t];
  return (m.vertices[tri[0]] + m.vertices[tri[1]] + m.vertices[tri[2]]) / 3.0;
}

// Vertex ids with exact duplicates merged (positions identical after rounding to 1e-12 m).
std::vector<int> canonical_vertices(const TriangleMesh& m, int* duplicates) {
  std::map<std::array<long long, 3>, int> seen;
  std::vector<int> id(m.vertices.size());
  *duplicates = 0;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const auto& v = m.vertices[i];
    const std::array<long long, 3> key = {std::llround(v.x() * 1e12), std::llround(v.y() * 1e12), std::llround(v.z() * 1e12)};
    const auto [it, inserted] = seen.emplace(key, static_cast<int>(i));
    id[i] = it->second;
    if (!inserted) ++*duplicates;
  }
  return id;
}
}  // namespace

const char* fault_kind_name(FaultKind kind) {
  switch (kind) {
    case FaultKind::kBoundaryEdge: return "boundary_edge";
    case FaultKind::kNonmanifoldEdge: return "nonmanifold_edge";
    case FaultKind::kMisorientedEdge: return "misoriented_edge";
    case FaultKind::kSelfIntersection: return "self_intersection";
  }
  return "unknown";
}

std::vector<std::string> MeshHealth::problems() const {
  // Each line carries the first example of its own kind of fault, if there is one.
  auto mm = [](const Eigen::Vector3d& p) { return fmt::format("[{:.3f}, {:.3f}, {:.3f}]", units::m_to_mm(p.x()), units::m_to_mm(p.y()), units::m_to_mm(p.z())); };
  auto example = [&](FaultKind kind) -> std::string {
    for (const auto& f : faults) {
      if (f.kind != kind) continue;
      if (f.edge) return fmt::format(" (e.g. the edge from {} to {} mm, of triangle {})", mm((*f.edge)[0]), mm((*f.edge)[1]), f.triangle);
      return fmt::format(" (e.g. triangle {} near {} mm)", f.triangle, mm(f.point));
    }
    return "";
  };
  std::vector<std::string> out;
  auto add = [&](int n, const char* what, std::optional<FaultKind> kind = std::nullopt) {
    if (n > 0) out.push_back(fmt::format("{} {}", n, what) + (kind ? example(*kind) : ""));
  };
  if (triangles == 0) out.push_back("no triangles");
  add(duplicate_vertices, "duplicate vertices (repairable: merge)");
  add(boundary_edges, "boundary edges: the mesh is open (has holes), so it encloses no volume", FaultKind::kBoundaryEdge);
  add(nonmanifold_edges, "non-manifold edges (shared by more than two triangles)", FaultKind::kNonmanifoldEdge);
  add(misoriented_edges, "edges whose triangles are oriented inconsistently (repairable: orient)", FaultKind::kMisorientedEdge);
  add(degenerate_faces, "degenerate (zero-area) triangles");
  add(self_intersections, "pairs of self-intersecting triangles", FaultKind::kSelfIntersection);
  if (outward_defined() && !outward) out.push_back("the surface faces inward (repairable: orient)");
  if (!self_intersection_checked) out.push_back("self-intersections not checked: the mesh is not a valid surface");
  return out;
}

// Keeps up to kMaxFaultExamples examples of each kind.
static void note_fault(MeshHealth& h, FaultLocation f) {
  const auto n = std::count_if(h.faults.begin(), h.faults.end(), [&](const FaultLocation& g) { return g.kind == f.kind; });
  if (static_cast<std::size_t>(n) < kMaxFaultExamples) h.faults.push_back(std::move(f));
}

// The cheap part of the check: vertex duplicates, the edge topology and outwardness, without
// CGAL. Enough for the repair decisions.
static MeshHealth check_topology(const TriangleMesh& mesh) {
  MeshHealth h;
  h.vertices = static_cast<int>(mesh.vertices.size());
  h.triangles = static_cast<int>(mesh.triangles.size());
  const std::vector<int> id = canonical_vertices(mesh, &h.duplicate_vertices);

  // Edge topology on the merged vertices: each undirected edge should have exactly two
  // triangles, traversing it in opposite directions.
  struct EdgeUse {
    int count = 0, forward = 0, first_triangle = -1;
    int from = -1, to = -1;  // the mesh's vertices at the ends, as the first triangle uses it
  };
  std::map<std::pair<int, int>, EdgeUse> edges;
  for (int t = 0; t < h.triangles; ++t) {
    const auto& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const int a = id[tri[k]], b = id[tri[(k + 1) % 3]];
      EdgeUse& e = edges[{std::min(a, b), std::max(a, b)}];
      ++e.count;
      e.forward += a < b ? 1 : 0;
      if (e.first_triangle < 0) {
        e.first_triangle = t;
        e.from = tri[k];
        e.to = tri[(k + 1) % 3];
      }
    }
  }
  // An edge fault is located by the edge itself: its two endpoints and its midpoint.
  auto note = [&](FaultKind kind, const EdgeUse& e) {
    const Eigen::Vector3d& a = mesh.vertices[e.from];
    const Eigen::Vector3d& b = mesh.vertices[e.to];
    note_fault(h, {kind, e.first_triangle, 0.5 * (a + b), std::array<Eigen::Vector3d, 2>{a, b}});
  };
  for (const auto& [key, e] : edges) {
    if (e.count == 1) {
      ++h.boundary_edges;
      note(FaultKind::kBoundaryEdge, e);
    } else if (e.count > 2) {
      ++h.nonmanifold_edges;
      note(FaultKind::kNonmanifoldEdge, e);
    } else if (e.forward != 1) {
      ++h.misoriented_edges;
      note(FaultKind::kMisorientedEdge, e);
    }
  }
  h.closed = h.boundary_edges == 0 && h.triangles > 0;
  h.manifold = h.nonmanifold_edges == 0;
  h.consistently_oriented = h.misoriented_edges == 0;

  // Outward: the enclosed signed volume of the mesh as given is positive.
  if (h.outward_defined()) h.outward = polyhedron_unit_properties(mesh).mass_kg > 0.0;
  return h;
}

MeshHealth check_mesh(const TriangleMesh& mesh) {
  MeshHealth h = check_topology(mesh);

  // CGAL on a merged, oriented copy: degenerate faces and self-intersections.
  Soup soup = to_soup(mesh);
  PMP::merge_duplicate_points_in_polygon_soup(soup.points, soup.polygons);
  PMP::orient_polygon_soup(soup.points, soup.polygons);
  if (PMP::is_polygon_soup_a_polygon_mesh(soup.polygons)) {
    SurfaceMesh sm;
    PMP::polygon_soup_to_polygon_mesh(soup.points, soup.polygons, sm);
    std::vector<SurfaceMesh::Face_index> degenerate;
    PMP::degenerate_faces(sm, std::back_inserter(degenerate));
    h.degenerate_faces = static_cast<int>(degenerate.size());
    std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> crossings;
    PMP::self_intersections(sm, std::back_inserter(crossings));
    h.self_intersections = static_cast<int>(crossings.size());
    for (const auto& c : crossings) {
      const int t = static_cast<int>(c.first.idx());
      if (t < h.triangles) note_fault(h, {FaultKind::kSelfIntersection, t, centroid(mesh, t), std::nullopt});
    }
    h.self_intersection_checked = true;
  }
  return h;
}

RepairResult repair_mesh(const TriangleMesh& mesh) {
  RepairResult r;
  Soup soup = to_soup(mesh);
  const std::size_t merged = PMP::merge_duplicate_points_in_polygon_soup(soup.points, soup.polygons);
  if (merged > 0) r.actions.push_back(fmt::format("merged {} duplicate vertices", merged));
  const MeshHealth before = check_topology(from_soup(soup, mesh.name));
  if (!before.consistently_oriented) {
    const bool clean = PMP::orient_polygon_soup(soup.points, soup.polygons);
    r.actions.push_back(clean ? "oriented the triangles consistently"
                              : "oriented the triangles consistently (non-manifold vertices were duplicated)");
  }
  r.mesh = from_soup(soup, mesh.name);
  const MeshHealth mid = check_topology(r.mesh);
  if (mid.outward_defined() && !mid.outward) {
    for (auto& t : r.mesh.triangles) std::swap(t[1], t[2]);
    r.actions.push_back("reversed every triangle so the surface faces outward");
  }
  return r;
}

}  // namespace stewie::geometry
