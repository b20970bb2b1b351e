// Finite elements against closed forms (docs/fe.md): each test states its element type (C3D10,
// Gmsh's second-order tetrahedra) and mesh size, and a tolerance with its reason.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "geometry/tet_mesh.h"
#include "geometry/units.h"
#include "loads/fe/calculix.h"
#include "loads/fe/convergence.h"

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

// Adds to `F` the consistent loads of the uniform traction `t_Pa` on the boundary triangles
// lying in the plane x = `x`: a flat six-node triangle's corners get 0, its midsides a third of
// its area each. Returns the area loaded.
double add_face_traction(const TetMesh& m, double x, const Eigen::Vector3d& t_Pa, std::vector<Eigen::Vector3d>& F) {
  double area = 0;
  for (const auto& t : m.boundary) {
    bool on = true;
    for (int k = 0; k < 6; ++k) on = on && std::abs(m.nodes_S_m[t[k]].x() - x) < 1e-9;
    if (!on) continue;
    const double a = 0.5 * (m.nodes_S_m[t[1]] - m.nodes_S_m[t[0]]).cross(m.nodes_S_m[t[2]] - m.nodes_S_m[t[0]]).norm();
    area += a;
    for (int k = 3; k < 6; ++k) F[t[k]] += t_Pa * a / 3.0;
  }
  return area;
}

// The cantilever below on mesh `m` of its box: clamped at x = -50 mm (every node held), 100 N
// down (-z) at its tip spread over the tip face by the consistent loads of a uniform traction
// (a body field would be wrong here). The problem points at `m`.
constexpr double kCantileverLoad_N = 100.0;
Problem cantilever_problem(const TetMesh& m) {
  Problem p;
  p.mesh = &m;
  p.material = {kAlE_Pa, kAlNu, kAlRho};
  for (int n : nodes_at_x(m, -0.05)) p.supports.push_back({n, {true, true, true}});
  p.nodal_force_N.assign(m.nodes_S_m.size(), Eigen::Vector3d::Zero());
  add_face_traction(m, 0.05, Eigen::Vector3d(0, 0, -kCantileverLoad_N / 1e-4), p.nodal_force_N);
  return p;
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
  const Problem p = cantilever_problem(m);
  Eigen::Vector3d load = Eigen::Vector3d::Zero();  // the whole tip face loaded: 100 N
  for (const auto& f : p.nodal_force_N) load += f;
  EXPECT_NEAR(load.z(), -kCantileverLoad_N, 1e-12 * kCantileverLoad_N);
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

// The cantilever above on three meshes, 6, 3 and 1.5 mm (r = 2), its tip deflection taken as the
// load's work-conjugate sum(F . u) / P (the compliance: a displacement FE solution is too stiff,
// so it grows as the mesh is refined). Richardson over the three (loads/fe/convergence.h),
// asserted: (a) monotonic convergence from below; (b) an order between 0.8 and 4 (4 is the
// compliance's order for quadratic elements on a smooth solution; the clamped face's edges are
// singular and hold it near 1.1 to 1.7 here); (c) the extrapolated deflection nearer
// Timoshenko's, P L^3 / (3 E I) + P L / (k G A) with Cowper's k = 10 (1 + nu) / (12 + 11 nu),
// than the finest mesh's; (d) a GCI of the finest under 0.5 %. Not asserted, because it is
// not so: that the GCI brackets the difference to Timoshenko. The remaining -0.8 % is the
// model (the fully clamped end is stiffer than a beam's clamp), not the mesh. At r = 1.4
// (5, 3.5, 2.5 mm) the meshes' own noise (Gmsh's meshes are not nested; 2.5 and 2.47 mm differ
// by 1.7e-4) is as large as the steps (1e-3) and the study is not monotonic.
TEST(FeClosedForm, CantileverConvergenceStudy) {
  std::array<loads::fe::MeshValue, 3> study;
  const std::array<double, 3> sizes_m = {6e-3, 3e-3, 1.5e-3};
  for (int k = 0; k < 3; ++k) {
    const TetMesh m = geometry::mesh_solid(geometry::Box{{0.1, 0.01, 0.01}}, {sizes_m[k], {}});
    const Problem p = cantilever_problem(m);
    const auto s = loads::fe::solve_static(p);
    double work = 0;
    for (std::size_t i = 0; i < m.nodes_S_m.size(); ++i) work += p.nodal_force_N[i].dot(s.u_m[i]);
    study[k] = {sizes_m[k], work / kCantileverLoad_N};
    std::printf("cantilever at %.1f mm: %zu tets, tip %.7e m, %.2f s\n", units::m_to_mm(sizes_m[k]), m.tets.size(),
                study[k].value, m.mesh_seconds + s.solve_seconds);
  }
  const loads::fe::Richardson r = loads::fe::richardson(study);
  const double I = 0.01 * std::pow(0.01, 3) / 12, A = 1e-4, L = 0.1, P = kCantileverLoad_N;
  const double G = kAlE_Pa / (2 * (1 + kAlNu)), k = 10 * (1 + kAlNu) / (12 + 11 * kAlNu);
  const double timoshenko = P * L * L * L / (3 * kAlE_Pa * I) + P * L / (k * G * A);
  std::printf("%s; Timoshenko %.7e m: finest %.5f, extrapolated %.5f of it\n", r.message.c_str(), timoshenko,
              study[2].value / timoshenko, r.extrapolated / timoshenko);
  ASSERT_EQ(r.convergence, loads::fe::Convergence::kMonotonic) << r.message;
  EXPECT_LT(study[0].value, study[1].value);
  EXPECT_LT(study[1].value, study[2].value);
  EXPECT_GT(r.order, 0.8);
  EXPECT_LT(r.order, 4.0);
  EXPECT_LT(std::abs(r.extrapolated - timoshenko), std::abs(study[2].value - timoshenko));
  EXPECT_LT(r.gci_fine, 0.005);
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

  // The modal masses (1e-3 relative: CalculiX prints 7 digits). The total is the beam's mass
  // along x, y, z and its inertia about the centroid's axes, m (b^2 + h^2) / 12 about x and
  // m (L^2 + h^2) / 12 about y and z. The six rigid motions carry all of it; the elastic modes
  // are mass-orthogonal to every rigid motion, so they carry none along any axis (a bending mode
  // in z no more than one in y): under 1e-9 of the total.
  const double mass = kAlRho * m.volume_m3;
  const std::array<double, 6> total = {mass, mass, mass, mass * 2 * 25e-6 / 12, mass * (L * L + 25e-6) / 12,
                                       mass * (L * L + 25e-6) / 12};
  ASSERT_EQ(s.effective_mass.size(), s.frequency_hz.size());
  for (int c = 0; c < 6; ++c) {
    EXPECT_NEAR(s.total_mass[c] / total[c], 1.0, 1e-3) << "component " << c;
    double rigid = 0;
    for (int k = 0; k < 6; ++k) rigid += s.effective_mass[k][c];
    EXPECT_NEAR(rigid / total[c], 1.0, 1e-3) << "component " << c;
    for (std::size_t k = 6; k < s.effective_mass.size(); ++k) {
      EXPECT_LT(s.effective_mass[k][c], 1e-9 * total[c]) << "mode " << k + 1 << ", component " << c;
    }
  }
}
}  // namespace
}  // namespace stewie

namespace stewie {
namespace {
// A plate with a central hole in uniaxial tension: 200 x 50 x 2 mm aluminium (x by y by z), a
// 10 mm hole along z (d/W = 0.2), 1 kN along +x on the end x = +100 mm as the consistent loads
// of a uniform traction. The end x = -100 mm rests on rollers (u_x = 0 over the face: the
// symmetry plane of a plate twice as long, free to contract in y and z) and two of its corners
// take the rest of the rigid motion: (-L/2, -W/2, -t/2) in y and z, (-L/2, +W/2, -t/2) in z.
// C3D10, 2 mm globally (one element through the thickness), 0.3 mm within 5 mm of the hole's
// axis. Heywood's finite-width factor on the net section (Designing by Photoelasticity, 1952),
// Kt_n = 2 + (1 - d/W)^3 = 2.512 (Peterson's Stress Concentration Factors, Pilkey & Pilkey,
// 3rd ed., chapter 4: Howland's plane-stress values agree within 1 % at d/W = 0.2), measured as
// the peak sigma_xx over the hole's surface (at y = +-d/2) over the net-section stress
// F / ((W - d) t). Tolerance 5 %: the plate is 3D (t/d = 0.2 raises the mid-plane peak by about
// 1 % over plane stress and lowers it at the faces), the nodal stress is extrapolated from the
// integration points and averaged over the elements at the node, and the mesh at the hole is
// 0.3 mm (d / 33). Measured +1.6 % (0.2 mm at the hole: the same; t = 0.5 mm: +0.5 %, the
// thickness effect). Gmsh's Delaunay leaves a few slivers (radius ratio down to 2e-4) in the
// coarse part, where the stress is uniform: the quality is printed, not asserted.
TEST(FeClosedForm, PlateWithHoleStressConcentrationIsHeywoods) {
  const double L = 0.2, W = 0.05, t = 0.002, d = 0.01, F = 1000.0;
  const TetMesh m = geometry::mesh_plate_with_hole(L, W, t, d, {2e-3, {{Eigen::Vector3d::Zero(), 5e-3, 0.3e-3}}});
  std::printf("plate with a hole: %zu tets, %zu nodes, quality min %.3f mean %.3f, %.2f s\n", m.tets.size(),
              m.nodes_S_m.size(), m.quality_min, m.quality_mean, m.mesh_seconds);
  EXPECT_NEAR(m.volume_m3 / (L * W * t - units::kPi * d * d / 4 * t), 1.0, 1e-3);  // straight-sided near the hole
  Problem p;
  p.mesh = &m;
  p.material = {kAlE_Pa, kAlNu, kAlRho};
  // Two corners of the held end (Gmsh puts a node on every vertex of the B-rep).
  auto node_at = [&](const Eigen::Vector3d& x) {
    for (int n : nodes_at_x(m, -L / 2))
      if ((m.nodes_S_m[n] - x).norm() < 1e-9) return n;
    return -1;
  };
  const int c0 = node_at({-L / 2, -W / 2, -t / 2}), c1 = node_at({-L / 2, W / 2, -t / 2});
  ASSERT_GE(c0, 0);
  ASSERT_GE(c1, 0);
  for (int n : nodes_at_x(m, -L / 2)) p.supports.push_back({n, {true, n == c0, n == c0 || n == c1}});
  p.nodal_force_N.assign(m.nodes_S_m.size(), Eigen::Vector3d::Zero());
  EXPECT_NEAR(add_face_traction(m, L / 2, Eigen::Vector3d(F / (W * t), 0, 0), p.nodal_force_N), W * t, 1e-12);
  const auto s = loads::fe::solve_static(p);
  std::printf("plate with a hole: solved in %.2f s\n", s.solve_seconds);
  EXPECT_NEAR(s.support_reaction_N.x(), -F, 1e-6 * F);
  double peak = 0;
  Eigen::Vector3d at = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < m.nodes_S_m.size(); ++i) {
    const Eigen::Vector3d& x = m.nodes_S_m[i];
    if (std::abs(x.head<2>().norm() - d / 2) > 1e-7 || s.stress_Pa[i][0] <= peak) continue;
    peak = s.stress_Pa[i][0];
    at = x;
  }
  const double nominal = F / ((W - d) * t), heywood = 2 + std::pow(1 - d / W, 3);
  std::printf("Kt_n %.4f at (%.3f, %.3f, %.3f) mm, Heywood %.4f, ratio %.4f\n", peak / nominal, units::m_to_mm(at.x()),
              units::m_to_mm(at.y()), units::m_to_mm(at.z()), heywood, peak / nominal / heywood);
  EXPECT_LT(std::abs(at.x()), 0.1 * d) << "the peak belongs at y = +-d/2";
  EXPECT_NEAR(peak / nominal / heywood, 1.0, 0.05);
}

// A clamped circular plate: a disc 100 mm across and 2 mm thick (a/h = 25), aluminium, every
// node on its rim held. C3D10, 2 mm (one element through the thickness). Leissa, Vibration of
// Plates (NASA SP-160, 1969), chapter 2, the clamped circular plate's first (axisymmetric) mode:
// f = lambda^2 / (2 pi a^2) sqrt(D / (rho h)), lambda^2 = 10.2158, D = E h^3 / (12 (1 - nu^2)).
// Tolerance 2 %: Kirchhoff's plate has no shear or rotary inertia (Mindlin's lowers f by about
// 0.5 % at h/a = 0.04), the clamp also holds the rim's Poisson contraction, and one quadratic
// element through the thickness is slightly stiff in bending.
TEST(FeClosedForm, ClampedCircularPlateFirstFrequencyIsLeissas) {
  const double a = 0.05, h = 0.002;
  const TetMesh m = geometry::mesh_solid(geometry::Cylinder{a, h, 2}, {2e-3, {}});
  std::printf("disc: %zu tets, %zu nodes, quality min %.3f mean %.3f, %.2f s\n", m.tets.size(), m.nodes_S_m.size(),
              m.quality_min, m.quality_mean, m.mesh_seconds);
  Problem p;
  p.mesh = &m;
  p.material = {kAlE_Pa, kAlNu, kAlRho};
  for (std::size_t i = 0; i < m.nodes_S_m.size(); ++i)
    if (std::abs(m.nodes_S_m[i].head<2>().norm() - a) < 1e-7) p.supports.push_back({static_cast<int>(i)});
  const auto s = loads::fe::solve_modal(p, 3);
  for (std::size_t k = 0; k < s.frequency_hz.size(); ++k)
    std::printf("disc mode %zu: %.6g Hz\n", k + 1, s.frequency_hz[k]);
  std::printf("disc: solved in %.2f s\n", s.solve_seconds);
  const double D = kAlE_Pa * std::pow(h, 3) / (12 * (1 - kAlNu * kAlNu));
  const double f1 = 10.2158 / (2 * units::kPi * a * a) * std::sqrt(D / (kAlRho * h));
  std::printf("disc: f1 %.6g Hz, Leissa %.6g Hz, ratio %.4f\n", s.frequency_hz[0], f1, s.frequency_hz[0] / f1);
  EXPECT_NEAR(s.frequency_hz[0] / f1, 1.0, 0.02) << s.frequency_hz[0] << " Hz against " << f1;

  // Its effective mass along z against Kirchhoff's mode W(r) = J0(l r / a) - J0(l) / I0(l) I0(l r / a):
  // (integral of W dA)^2 / (A integral of W^2 dA) of the plate's mass rho pi a^2 h (0.531), to 2 %
  // as the frequency. By symmetry the axisymmetric mode moves nothing along x or y nor about z,
  // and the next two (one nodal diameter) nothing along z: under 1e-9 of the mass. CalculiX's
  // total leaves out the clamped rim's nodes: a little under rho V.
  const double l = std::sqrt(10.2158);
  double w = 0, w2 = 0;  // the integrals of W r dr and W^2 r dr over r / a in [0, 1] (midpoints)
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const double r = (i + 0.5) / n;
    const double W =
        std::cyl_bessel_j(0, l * r) - std::cyl_bessel_j(0, l) / std::cyl_bessel_i(0, l) * std::cyl_bessel_i(0, l * r);
    w += W * r / n;
    w2 += W * W * r / n;
  }
  const double fraction = 2 * w * w / w2;  // (2 pi w)^2 / (pi 2 pi w2)
  const double mass = kAlRho * units::kPi * a * a * h;
  ASSERT_EQ(s.effective_mass.size(), 3u);
  const double mode1 = s.effective_mass[0][2] / mass;
  std::printf("disc: mode 1 carries %.4f of the mass along z, Kirchhoff %.4f, ratio %.4f; total %.4f of rho V\n",
              mode1, fraction, mode1 / fraction, s.total_mass[2] / mass);
  EXPECT_NEAR(mode1 / fraction, 1.0, 0.02);
  for (int c : {0, 1, 5}) EXPECT_LT(s.effective_mass[0][c], 1e-9 * mass) << "component " << c;
  for (int k : {1, 2}) EXPECT_LT(s.effective_mass[k][2], 1e-9 * mass) << "mode " << k + 1;
  EXPECT_GT(s.total_mass[2], 0.9 * mass);
  EXPECT_LT(s.total_mass[2], mass);
}
}  // namespace
}  // namespace stewie
