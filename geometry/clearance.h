#pragma once
// Minimum distance between rigid triangle meshes at given poses (CGAL AABB trees behind a
// plain interface). Trees are built once per mesh, in the mesh's own frame; each query maps
// the other mesh's sample points into it, so a sweep over poses never rebuilds a tree.

#include <limits>
#include <memory>
#include <vector>

#include "geometry/mesh.h"

namespace stewie::geometry {

struct ClearanceResult {
  double distance_m = 0.0;  ///< minimum distance found (0 when the meshes intersect)
  bool intersecting = false;
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();  ///< where the minimum occurs (on A or B), in W
};

class ClearanceModel {
 public:
  /// `meshes` in their own body frames. `sample_spacing_m`: edges are sampled at most this far
  /// apart besides the vertices. Each sample's distance to the other surface is exact, so the
  /// reported distance is an upper bound that exceeds the true one by at most half the spacing
  /// (when the closest points lie inside two edges).
  ClearanceModel(std::vector<TriangleMesh> meshes, double sample_spacing_m);
  ~ClearanceModel();
  ClearanceModel(const ClearanceModel&) = delete;
  ClearanceModel& operator=(const ClearanceModel&) = delete;

  int size() const;
  /// Distance between mesh a at X_WA and mesh b at X_WB. Intersection is exact (triangle
  /// against tree, tested when the bounding spheres overlap); the distance is the minimum over
  /// both meshes' samples against the other's tree. Distances at or above `cutoff_m` are not
  /// resolved: the result is then only known to be >= cutoff_m (distance_m = cutoff_m), which
  /// lets a search for the smallest clearance skip most of the work. Thread-safe.
  ClearanceResult distance(int a, const Eigen::Isometry3d& X_WA, int b, const Eigen::Isometry3d& X_WB,
                           double cutoff_m = std::numeric_limits<double>::infinity()) const;
  /// A lower bound on the distance from bounding spheres (negative when they overlap).
  double lower_bound(int a, const Eigen::Isometry3d& X_WA, int b, const Eigen::Isometry3d& X_WB) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stewie::geometry
