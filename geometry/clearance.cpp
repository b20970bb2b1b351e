// The CGAL translation unit for distances (AABB trees).
#include "geometry/clearance.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cmath>
#include <set>

namespace stewie::geometry {
namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Triangle = K::Triangle_3;
using Primitive = CGAL::AABB_triangle_primitive<K, std::vector<Triangle>::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

Point to_point(const Eigen::Vector3d& v) { return Point(v.x(), v.y(), v.z()); }

struct Body {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // bounding sphere, body frame
  double radius = 0.0;
  Eigen::Vector3d box_min, box_max;  // bounding box, body frame
  // Distance from p (body frame) to the bounding box: a lower bound on the distance to the mesh.
  double box_distance(const Eigen::Vector3d& p) const {
    return (box_min - p).cwiseMax(p - box_max).cwiseMax(0.0).norm();
  }
  std::vector<Triangle> triangles;
  std::vector<Eigen::Vector3d> vertices;  // body frame
  std::vector<std::pair<int, int>> edges;  // unique edges longer than the sample spacing
  std::unique_ptr<Tree> tree;
};
}  // namespace

struct ClearanceModel::Impl {
  std::vector<Body> bodies;
  double spacing = 0.0;
};

ClearanceModel::ClearanceModel(std::vector<TriangleMesh> meshes, double spacing) : impl_(std::make_unique<Impl>()) {
  impl_->spacing = spacing;
  for (const auto& m : meshes) {
    Body b;
    for (const auto& t : m.triangles)
      b.triangles.emplace_back(to_point(m.vertices[t[0]]), to_point(m.vertices[t[1]]), to_point(m.vertices[t[2]]));
    // Samples: every vertex, plus points along each edge longer than the spacing.
    b.vertices = m.vertices;
    std::set<std::pair<int, int>> edges;
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k) edges.insert({std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])});
    for (const auto& e : edges)
      if ((m.vertices[e.first] - m.vertices[e.second]).norm() > spacing) b.edges.push_back(e);
    const Box3 box = bounding_box(m);
    b.centre = 0.5 * (box.min + box.max);
    b.box_min = box.min;
    b.box_max = box.max;
    for (const auto& v : m.vertices) b.radius = std::max(b.radius, (v - b.centre).norm());
    b.tree = std::make_unique<Tree>(b.triangles.begin(), b.triangles.end());
    b.tree->accelerate_distance_queries();
    impl_->bodies.push_back(std::move(b));
  }
}

ClearanceModel::~ClearanceModel() = default;

int ClearanceModel::size() const { return static_cast<int>(impl_->bodies.size()); }

double ClearanceModel::lower_bound(int a, const Eigen::Isometry3d& X_WA, int b, const Eigen::Isometry3d& X_WB) const {
  const Body& A = impl_->bodies[a];
  const Body& B = impl_->bodies[b];
  return (X_WA * A.centre - X_WB * B.centre).norm() - A.radius - B.radius;
}

ClearanceResult ClearanceModel::distance(int a, const Eigen::Isometry3d& X_WA, int b, const Eigen::Isometry3d& X_WB,
                                         double cutoff) const {
  ClearanceResult r;
  r.distance_m = cutoff;
  const double lower = lower_bound(a, X_WA, b, X_WB);
  if (lower >= cutoff) return r;
  // Exact intersection test, when the bounding spheres overlap: the smaller mesh's triangles,
  // mapped into the larger one's frame, against its tree.
  if (lower < 0.0) {
    const bool a_small = impl_->bodies[a].triangles.size() <= impl_->bodies[b].triangles.size();
    const Body& small = impl_->bodies[a_small ? a : b];
    const Body& large = impl_->bodies[a_small ? b : a];
    const Eigen::Isometry3d X_W_large = a_small ? X_WB : X_WA;
    const Eigen::Isometry3d X_large_small = X_W_large.inverse() * (a_small ? X_WA : X_WB);
    auto map = [&](const Point& p) { return X_large_small * Eigen::Vector3d(p.x(), p.y(), p.z()); };
    for (const Triangle& t : small.triangles) {
      const Eigen::Vector3d p0 = map(t[0]);
      if (large.tree->do_intersect(Triangle(to_point(p0), to_point(map(t[1])), to_point(map(t[2]))))) {
        r.intersecting = true;
        r.distance_m = 0.0;
        r.point_W = X_W_large * p0;
        return r;
      }
    }
  }
  // Distance: vertices of each mesh against the other's tree, then points along the edges that
  // could still hold something closer. Along an edge of length l with end distances d_p, d_q the
  // distance is 1-Lipschitz, so it cannot fall below (d_p + d_q - l) / 2. Bounding-box lower
  // bounds stand in for distances not worth computing.
  double best = cutoff;
  const double spacing = impl_->spacing;
  auto scan = [&](const Body& from, const Eigen::Isometry3d& X_W_from, const Body& to, const Eigen::Isometry3d& X_W_to) {
    const Eigen::Isometry3d X_to_from = X_W_to.inverse() * X_W_from;
    auto at_least = [&](const Eigen::Vector3d& s_from) {
      const Eigen::Vector3d p = X_to_from * s_from;
      const double lb = to.box_distance(p);
      if (lb >= best) return lb;
      const double d = std::sqrt(CGAL::to_double(to.tree->squared_distance(to_point(p))));
      if (d < best) {
        best = d;
        r.point_W = X_W_from * s_from;
      }
      return d;
    };
    std::vector<double> dv(from.vertices.size());
    for (std::size_t i = 0; i < from.vertices.size(); ++i) dv[i] = at_least(from.vertices[i]);
    for (const auto& [i, j] : from.edges) {
      const Eigen::Vector3d p = from.vertices[i], q = from.vertices[j];
      const double len = (q - p).norm();
      if (0.5 * (dv[i] + dv[j] - len) >= best) continue;
      const int n = static_cast<int>(std::ceil(len / spacing));
      for (int k = 1; k < n; ++k) at_least(p + (q - p) * (static_cast<double>(k) / n));
    }
  };
  scan(impl_->bodies[b], X_WB, impl_->bodies[a], X_WA);
  scan(impl_->bodies[a], X_WA, impl_->bodies[b], X_WB);
  r.distance_m = best;
  return r;
}

}  // namespace stewie::geometry
