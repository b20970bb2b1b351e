#include "geometry/shapes.h"

#include <cmath>
#include <fmt/format.h>

#include "geometry/units.h"

namespace stewie::geometry {
namespace {
using units::kPi;

// Inertia of a solid of revolution about its centroid: `axial` about the axis, `transverse`
// about any perpendicular axis through the centroid.
Eigen::Matrix3d axisymmetric(double axial, double transverse, int axis) {
  Eigen::Matrix3d I = Eigen::Matrix3d::Identity() * transverse;
  I(axis, axis) = axial;
  return I;
}

const char* axis_name(int axis) { return axis == 0 ? "x" : axis == 1 ? "y" : "z"; }

struct Describe {
  std::string operator()(const Box& b) const {
    return fmt::format("box {:.4g} x {:.4g} x {:.4g} mm", units::m_to_mm(b.size_m.x()),
                       units::m_to_mm(b.size_m.y()), units::m_to_mm(b.size_m.z()));
  }
  std::string operator()(const Cylinder& c) const {
    return fmt::format("cylinder r={:.4g} mm l={:.4g} mm ({})", units::m_to_mm(c.radius_m),
                       units::m_to_mm(c.length_m), axis_name(c.axis));
  }
  std::string operator()(const Tube& t) const {
    return fmt::format("tube r={:.4g}/{:.4g} mm l={:.4g} mm ({})", units::m_to_mm(t.outer_radius_m),
                       units::m_to_mm(t.inner_radius_m), units::m_to_mm(t.length_m),
                       axis_name(t.axis));
  }
  std::string operator()(const Sphere& s) const {
    return fmt::format("sphere r={:.4g} mm", units::m_to_mm(s.radius_m));
  }
  std::string operator()(const MeshShape& m) const {
    return fmt::format("mesh {} ({} triangles)", m.source, m.mesh->triangles.size());
  }
};

// Closed-form volume and centroidal inertia at unit density (standard results, e.g. Meriam &
// Kraige, Engineering Mechanics: Dynamics, Table D/4).
struct UnitProperties {
  MassProperties operator()(const Box& b) const {
    const double V = b.size_m.prod();
    const Eigen::Vector3d s2 = b.size_m.cwiseProduct(b.size_m);
    MassProperties mp;
    mp.mass_kg = V;
    mp.I_Bcm_B = (V / 12.0) * Eigen::Vector3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y())
                                  .asDiagonal();
    return mp;
  }
  MassProperties operator()(const Cylinder& c) const {
    const double r2 = c.radius_m * c.radius_m;
    const double V = kPi * r2 * c.length_m;
    MassProperties mp;
    mp.mass_kg = V;
    mp.I_Bcm_B = axisymmetric(V * r2 / 2.0, V * (3.0 * r2 + c.length_m * c.length_m) / 12.0, c.axis);
    return mp;
  }
  MassProperties operator()(const Tube& t) const {
    const double ro2 = t.outer_radius_m * t.outer_radius_m;
    const double ri2 = t.inner_radius_m * t.inner_radius_m;
    const double V = kPi * (ro2 - ri2) * t.length_m;
    MassProperties mp;
    mp.mass_kg = V;
    mp.I_Bcm_B = axisymmetric(V * (ro2 + ri2) / 2.0,
                              V * (3.0 * (ro2 + ri2) + t.length_m * t.length_m) / 12.0, t.axis);
    return mp;
  }
  MassProperties operator()(const Sphere& s) const {
    const double r2 = s.radius_m * s.radius_m;
    const double V = 4.0 / 3.0 * kPi * r2 * s.radius_m;
    MassProperties mp;
    mp.mass_kg = V;
    mp.I_Bcm_B = Eigen::Matrix3d::Identity() * (0.4 * V * r2);
    return mp;
  }
  MassProperties operator()(const MeshShape& m) const { return m.unit_properties; }
};

// Surface meshes of the simple solids, outward oriented.
struct Tessellate {
  int n;
  // Maps local (u, v, w) with w along the axis to the frame's (x, y, z).
  static Eigen::Vector3d along(int axis, double u, double v, double w) {
    if (axis == 0) return {w, u, v};
    if (axis == 1) return {v, w, u};
    return {u, v, w};
  }
  static void quad(TriangleMesh& m, int a, int b, int c, int d) {
    m.triangles.push_back({a, b, c});
    m.triangles.push_back({a, c, d});
  }
  TriangleMesh operator()(const Box& b) const {
    TriangleMesh m;
    const Eigen::Vector3d h = b.size_m / 2;
    for (int i = 0; i < 8; ++i) m.vertices.emplace_back((i & 1 ? 1 : -1) * h.x(), (i & 2 ? 1 : -1) * h.y(), (i & 4 ? 1 : -1) * h.z());
    quad(m, 0, 2, 3, 1);  // -z
    quad(m, 4, 5, 7, 6);  // +z
    quad(m, 0, 1, 5, 4);  // -y
    quad(m, 2, 6, 7, 3);  // +y
    quad(m, 0, 4, 6, 2);  // -x
    quad(m, 1, 3, 7, 5);  // +x
    return m;
  }
  // A ring-walled solid of revolution: outer radius ro, inner ri (0 = solid), length l.
  TriangleMesh revolve(double ro, double ri, double l, int axis) const {
    TriangleMesh m;
    const double h = l / 2;
    const bool hollow = ri > 0;
    const int per = hollow ? 4 : 2;  // vertices per angle: outer bottom/top (+ inner bottom/top)
    for (int i = 0; i < n; ++i) {
      const double a = 2 * kPi * i / n, c = std::cos(a), s = std::sin(a);
      m.vertices.push_back(along(axis, ro * c, ro * s, -h));
      m.vertices.push_back(along(axis, ro * c, ro * s, h));
      if (hollow) {
        m.vertices.push_back(along(axis, ri * c, ri * s, -h));
        m.vertices.push_back(along(axis, ri * c, ri * s, h));
      }
    }
    const int c0 = static_cast<int>(m.vertices.size());
    if (!hollow) {
      m.vertices.push_back(along(axis, 0, 0, -h));
      m.vertices.push_back(along(axis, 0, 0, h));
    }
    // (u, v, w) is right-handed for every axis choice above, so one winding serves all.
    for (int i = 0; i < n; ++i) {
      const int j = (i + 1) % n;
      const int o0 = per * i, o1 = per * i + 1, p0 = per * j, p1 = per * j + 1;
      quad(m, o0, p0, p1, o1);  // outer wall
      if (hollow) {
        const int i0 = per * i + 2, i1 = per * i + 3, q0 = per * j + 2, q1 = per * j + 3;
        quad(m, i0, i1, q1, q0);  // inner wall
        quad(m, o0, i0, q0, p0);  // bottom ring
        quad(m, o1, p1, q1, i1);  // top ring
      } else {
        m.triangles.push_back({c0, p0, o0});      // bottom cap
        m.triangles.push_back({c0 + 1, o1, p1});  // top cap
      }
    }
    return m;
  }
  TriangleMesh operator()(const Cylinder& c) const { return revolve(c.radius_m, 0.0, c.length_m, c.axis); }
  TriangleMesh operator()(const Tube& t) const { return revolve(t.outer_radius_m, t.inner_radius_m, t.length_m, t.axis); }
  TriangleMesh operator()(const Sphere& s) const {
    TriangleMesh m;
    const int rings = n / 2;
    m.vertices.emplace_back(0, 0, -s.radius_m);
    for (int r = 1; r < rings; ++r) {
      const double th = kPi * r / rings, z = -s.radius_m * std::cos(th), rho = s.radius_m * std::sin(th);
      for (int i = 0; i < n; ++i) m.vertices.emplace_back(rho * std::cos(2 * kPi * i / n), rho * std::sin(2 * kPi * i / n), z);
    }
    m.vertices.emplace_back(0, 0, s.radius_m);
    const int top = static_cast<int>(m.vertices.size()) - 1;
    auto ring = [&](int r, int i) { return 1 + (r - 1) * n + (i % n); };
    for (int i = 0; i < n; ++i) m.triangles.push_back({0, ring(1, i + 1), ring(1, i)});
    for (int r = 1; r + 1 < rings; ++r)
      for (int i = 0; i < n; ++i) quad(m, ring(r, i), ring(r, i + 1), ring(r + 1, i + 1), ring(r + 1, i));
    for (int i = 0; i < n; ++i) m.triangles.push_back({top, ring(rings - 1, i), ring(rings - 1, i + 1)});
    return m;
  }
  TriangleMesh operator()(const MeshShape& m) const { return *m.mesh; }
};
}  // namespace

std::string describe(const Shape& shape) { return std::visit(Describe{}, shape); }

double volume_m3(const Shape& shape) { return unit_density_properties(shape).mass_kg; }

MassProperties unit_density_properties(const Shape& shape) {
  return std::visit(UnitProperties{}, shape);
}

TriangleMesh tessellate(const Shape& shape, int segments) { return std::visit(Tessellate{segments}, shape); }

}  // namespace stewie::geometry
