#include "geometry/section.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/units.h"

namespace stewie::geometry {
using units::kPi;
using units::m_to_mm;

Section rectangle_section(double b, double h) {
  Section s;
  s.area_m2 = b * h;
  s.Iy_m4 = b * h * h * h / 12.0;
  s.Iz_m4 = h * b * b * b / 12.0;
  const double lo = std::min(b, h), hi = std::max(b, h);
  const double r = lo / hi;
  s.J_m4 = hi * lo * lo * lo * (1.0 / 3.0 - 0.21 * r * (1.0 - std::pow(r, 4) / 12.0));
  s.cy_m = b / 2.0;
  s.cz_m = h / 2.0;
  s.source = fmt::format("rectangle {:g} x {:g} mm", m_to_mm(b), m_to_mm(h));
  return s;
}

Section circle_section(double d) {
  Section s;
  s.area_m2 = kPi * d * d / 4.0;
  s.Iy_m4 = s.Iz_m4 = kPi * std::pow(d, 4) / 64.0;
  s.J_m4 = 2.0 * s.Iy_m4;
  s.cy_m = s.cz_m = d / 2.0;
  s.source = fmt::format("circle {:g} mm", m_to_mm(d));
  return s;
}

Section tube_section(double d_out, double d_in) {
  Section s;
  s.area_m2 = kPi * (d_out * d_out - d_in * d_in) / 4.0;
  s.Iy_m4 = s.Iz_m4 = kPi * (std::pow(d_out, 4) - std::pow(d_in, 4)) / 64.0;
  s.J_m4 = 2.0 * s.Iy_m4;
  s.cy_m = s.cz_m = d_out / 2.0;
  s.source = fmt::format("tube {:g} / {:g} mm", m_to_mm(d_out), m_to_mm(d_in));
  return s;
}

std::optional<Section> prism_section_along_x(const Part& part, double* length_m) {
  // The part's surface in its body frame: an extrusion along x has every vertex on an end plane.
  const TriangleMesh mesh = tessellate(part.shape, 64);
  if (mesh.vertices.empty()) return std::nullopt;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0;
  std::vector<Eigen::Vector3d> v;
  v.reserve(mesh.vertices.size());
  for (const auto& p : mesh.vertices) {
    v.push_back(part.X_BS * p);
    x0 = std::min(x0, v.back().x()), x1 = std::max(x1, v.back().x());
  }
  const double L = x1 - x0;
  if (!(L > 0.0)) return std::nullopt;
  const double tol = 1e-6 * L + 1e-9;
  for (const auto& p : v)
    if (std::abs(p.x() - x0) > tol && std::abs(p.x() - x1) > tol) return std::nullopt;
  // Exact mass properties at unit density, in the body frame.
  const MassProperties mp = reexpress(unit_density_properties(part.shape), part.X_BS);
  const double V = mp.mass_kg;
  Section s;
  s.area_m2 = V / L;
  // I_yy (about the centroid) = V L^2 / 12 + L int z^2 dA, and likewise for z.
  s.Iy_m4 = (mp.I_Bcm_B(1, 1) - V * L * L / 12.0) / L;
  s.Iz_m4 = (mp.I_Bcm_B(2, 2) - V * L * L / 12.0) / L;
  const double Ip = mp.I_Bcm_B(0, 0) / L;
  if (const Box* box = std::get_if<Box>(&part.shape)) {
    // A box: its extent across x, in the body frame, is a rectangle.
    const Eigen::Vector3d e = (part.X_BS.linear() * box->size_m).cwiseAbs();
    s.J_m4 = rectangle_section(e.y(), e.z()).J_m4;
  } else {
    s.J_m4 = std::pow(s.area_m2, 4) / (4.0 * kPi * kPi * Ip);
  }
  for (const auto& p : v) {
    s.cy_m = std::max(s.cy_m, std::abs(p.y() - mp.p_BoBcm_B.y()));
    s.cz_m = std::max(s.cz_m, std::abs(p.z() - mp.p_BoBcm_B.z()));
  }
  s.source = fmt::format("from part {} (a prism along x, {:.2f} mm^2)", part.name, units::m2_to_mm2(s.area_m2));
  if (length_m) *length_m = L;
  return s;
}

}  // namespace stewie::geometry
