#include "geometry/mesh.h"

namespace stewie::geometry {

Box3 bounding_box(const TriangleMesh& mesh) {
  Box3 b;
  for (const auto& v : mesh.vertices) {
    b.min = b.min.cwiseMin(v);
    b.max = b.max.cwiseMax(v);
  }
  return b;
}

MassProperties polyhedron_unit_properties(const TriangleMesh& mesh) {
  // Tetrahedra from a reference point near the mesh keep the terms small (less round-off).
  const Box3 box = bounding_box(mesh);
  const Eigen::Vector3d o = 0.5 * (box.min + box.max);
  double V = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // integral of r r^T dV about o
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]] - o, b = mesh.vertices[t[1]] - o, c = mesh.vertices[t[2]] - o;
    const double v = a.dot(b.cross(c)) / 6.0;  // signed volume of the tetrahedron (o, a, b, c)
    const Eigen::Vector3d s = a + b + c;
    V += v;
    first += v * s / 4.0;
    // Tetrahedron with a vertex at the origin: integral r r^T = v/20 (sum p p^T + s s^T).
    second += (v / 20.0) * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  MassProperties mp;
  mp.mass_kg = V;
  if (V == 0.0) return mp;
  const Eigen::Vector3d c_o = first / V;  // centroid from o
  mp.p_BoBcm_B = o + c_o;
  // Inertia about o from the second moment, then shift to the centroid.
  const Eigen::Matrix3d I_o = second.trace() * Eigen::Matrix3d::Identity() - second;
  mp.I_Bcm_B = I_o - V * (c_o.squaredNorm() * Eigen::Matrix3d::Identity() - c_o * c_o.transpose());
  return mp;
}

TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Isometry3d& X) {
  TriangleMesh out = mesh;
  for (auto& v : out.vertices) v = X * v;
  return out;
}

TriangleMesh scaled(const TriangleMesh& mesh, double factor) {
  TriangleMesh out = mesh;
  for (auto& v : out.vertices) v *= factor;
  return out;
}

}  // namespace stewie::geometry
