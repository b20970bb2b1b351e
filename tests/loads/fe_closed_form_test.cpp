// Finite elements against closed forms (docs/fe.md): each test states its element type (C3D10,
// Gmsh's second-order tetrahedra) and mesh size, and a tolerance with its reason.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/tet_mesh.h"
#include "geometry/units.h"
#include "loads/fe/calculix.h"

namespace stewie {
namespace {

using geometry::TetMesh;
using loads::fe::Problem;

constexpr double kAlE_Pa = 70e9, kAlNu = 0.33, kAlRho = 2700;

// Nodes within `tol` of the plane x = value.
std::vector<int> nodes_at_x(const TetMesh& m, double x, double tol = 1e-9) {
  std::vector<int> out;
  for (std::size_t i = 0; i < m.nodes_S_m.size(); ++i)
    if (std::abs(m.nodes_S_m[i].x() - x) < tol) out.push_back(static_cast<int>(i));
  return out;
}

// A cantilever, 100 x 10 x 10 mm aluminium, clamped at x = -50 mm, 100 N down (-z) at its tip
// spread over the tip face by the consistent loads of a uniform traction. C3D10 at 2.5 mm.
// Euler-Bernoulli: P L^3 / (3 E I). Tolerance 1 %: at L/h = 10 shear adds +0.8 % (Timoshenko)
// and the clamp's Poisson restraint takes about as much away (TOOLCHAIN.md's probe: -0.17 %).
TEST(FeClosedForm, CantileverTipDeflectionIsPL3Over3EI) {
  const geometry::Box box{{0.1, 0.01, 0.01}};
  const TetMesh m = geometry::mesh_solid(box, {2.5e-3, {}});
  EXPECT_NEAR(m.volume_m3, 1e-5, 1e-12);
  EXPECT_GT(m.quality_min, 0.1);
  Problem p;
  p.mesh = &m;
  p.material = {kAlE_Pa, kAlNu, kAlRho};
  for (int n : nodes_at_x(m, -0.05)) p.supports.push_back({n, {true, true, true}});
  // The tip face's consistent loads: a body field would be wrong here; integrate the traction
  // over the boundary's six-node triangles (corners get 0, midsides a third of each area).
  p.nodal_force_N.assign(m.nodes_S_m.size(), Eigen::Vector3d::Zero());
  double area = 0;
  for (const auto& t : m.boundary) {
    bool tip = true;
    for (int k = 0; k < 6; ++k) tip = tip && std::abs(m.nodes_S_m[t[k]].x() - 0.05) < 1e-9;
    if (!tip) continue;
    const double a = 0.5 * (m.nodes_S_m[t[1]] - m.nodes_S_m[t[0]]).cross(m.nodes_S_m[t[2]] - m.nodes_S_m[t[0]]).norm();
    area += a;
    for (int k = 3; k < 6; ++k) p.nodal_force_N[t[k]] += Eigen::Vector3d(0, 0, -100.0 / 1e-4 * a / 3.0);
  }
  EXPECT_NEAR(area, 1e-4, 1e-12);
  const auto s = loads::fe::solve_static(p);
  double tip = 0;
  const auto tip_nodes = nodes_at_x(m, 0.05);
  for (int n : tip_nodes) tip += s.u_m[n].z();
  tip /= tip_nodes.size();
  const double I = 0.01 * std::pow(0.01, 3) / 12;
  const double expected = -100.0 * std::pow(0.1, 3) / (3 * kAlE_Pa * I);
  EXPECT_NEAR(tip / expected, 1.0, 0.01) << "tip " << tip << " m, beam theory " << expected << " m";
  EXPECT_NEAR(s.support_reaction_N.z(), 100.0, 1e-6 * 100);
}

}  // namespace
}  // namespace stewie

namespace stewie {
namespace {
// A free-free beam, 200 x 5 x 5 mm aluminium, C3D10 at 2.5 mm (two elements through the
// depth). Euler-Bernoulli's first free-free bending mode: (4.7300 / L)^2 sqrt(E I / rho A) / 2 pi.
// Tolerance 1 %: at L/h = 40 shear and rotary inertia lower it by about 0.25 %.
TEST(FeClosedForm, FreeFreeBeamFirstBendingFrequency) {
  const geometry::Box box{{0.2, 0.005, 0.005}};
  const TetMesh m = geometry::mesh_solid(box, {2.5e-3, {}});
  Problem p;
  p.mesh = &m;
  p.material = {kAlE_Pa, kAlNu, kAlRho};
  const auto s = loads::fe::solve_modal(p, 10);
  for (std::size_t k = 0; k < s.frequency_hz.size(); ++k) std::printf("mode %zu: %.6g Hz\n", k + 1, s.frequency_hz[k]);
  const double A = 25e-6, I = std::pow(0.005, 4) / 12, L = 0.2;
  const double f1 = std::pow(4.73004 / L, 2) * std::sqrt(kAlE_Pa * I / (kAlRho * A)) / (2 * units::kPi);
  ASSERT_GE(s.frequency_hz.size(), 7u);
  EXPECT_NEAR(s.frequency_hz[6] / f1, 1.0, 0.01) << s.frequency_hz[6] << " Hz against " << f1;
}
}  // namespace
}  // namespace stewie
