#include "geometry/shapes.h"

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
};
}  // namespace

std::string describe(const Shape& shape) { return std::visit(Describe{}, shape); }

double volume_m3(const Shape& shape) { return unit_density_properties(shape).mass_kg; }

MassProperties unit_density_properties(const Shape& shape) {
  return std::visit(UnitProperties{}, shape);
}

}  // namespace stewie::geometry
