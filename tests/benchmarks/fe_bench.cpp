// Speed of one part's finite elements: Gmsh's C3D10 mesh and CalculiX's static solve of a disc
// 85 mm across and 4 mm thick (ABS-like, E 2.2 GPa) at 1 mm, about 107,000 tetrahedra and
// 171,000 nodes, held at three small patches under it and pressed down by 70 N on its top
// near the centre. One iteration (minutes); counters mesh_s and solve_s. Run with
// stewie_bench --benchmark_filter=Fe. CalculiX runs on one thread (loads/fe/calculix.cpp).
// Argument 0: SPOOLES (direct); 1: CalculiX's iterative solver (SOLVER=ITERATIVE CHOLESKY).
// On the 2-core development machine (shared, so slower under load): mesh 7.5 s; SPOOLES
// solves in 147 to 160 s (ccx over 99 % of it, 3.9 GB), 136 s and 6.7 GB on two threads (a
// STEWIE_CCX wrapper setting OMP_NUM_THREADS=2); the iterative solver in 112 s, the same sag.
#include <benchmark/benchmark.h>

#include <cmath>

#include "geometry/tet_mesh.h"
#include "geometry/units.h"
#include "loads/fe/calculix.h"

namespace {
using namespace stewie;

constexpr double kRadius_m = units::mm_to_m(42.5), kThickness_m = units::mm_to_m(4.0);

// The load's patch: the top face's triangles within 10 mm of the axis, a uniform pressure
// making 70 N down, as consistent loads (a six-node triangle's midsides take a third of its
// area each, its corners nothing).
void press_top(const geometry::TetMesh& m, double force_N, std::vector<Eigen::Vector3d>& F) {
  const auto& p = m.nodes_S_m;
  auto on_patch = [&](const std::array<int, 6>& t) {
    for (int k : t)
      if (std::abs(p[k].z() - kThickness_m / 2) > 1e-9 || p[k].head<2>().norm() > units::mm_to_m(10.0)) return false;
    return true;
  };
  auto area_of = [&](const std::array<int, 6>& t) { return 0.5 * (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]).norm(); };
  double area = 0;
  for (const auto& t : m.boundary)
    if (on_patch(t)) area += area_of(t);
  for (const auto& t : m.boundary) {
    if (!on_patch(t)) continue;
    for (int k = 3; k < 6; ++k) F[t[k]] += Eigen::Vector3d(0, 0, -force_N * area_of(t) / area / 3.0);
  }
}

// Three supports under the disc, 120 degrees apart at 35 mm from the axis: every node of the
// bottom face within 3 mm of each held in x, y and z.
std::vector<loads::fe::Support> three_patches(const geometry::TetMesh& m) {
  std::vector<loads::fe::Support> out;
  for (std::size_t i = 0; i < m.nodes_S_m.size(); ++i) {
    const Eigen::Vector3d& x = m.nodes_S_m[i];
    if (std::abs(x.z() + kThickness_m / 2) > 1e-9) continue;
    for (int k = 0; k < 3; ++k) {
      const double angle = units::deg_to_rad(90.0 + 120.0 * k);
      const Eigen::Vector2d c = units::mm_to_m(35.0) * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      if ((x.head<2>() - c).norm() < units::mm_to_m(3.0)) out.push_back({static_cast<int>(i)});
    }
  }
  return out;
}

void BM_FeDiscStatic(benchmark::State& state) {
  double mesh_s = 0, solve_s = 0, sag_m = 0, reaction_N = 0;
  std::size_t tets = 0, nodes = 0, held = 0;
  for (auto _ : state) {
    const geometry::TetMesh m = geometry::mesh_solid(geometry::Cylinder{kRadius_m, kThickness_m, 2}, {1e-3, {}});
    loads::fe::Problem p;
    p.mesh = &m;
    p.material = {units::GPa_to_Pa(2.2), 0.35, 1050};
    p.supports = three_patches(m);
    p.iterative = state.range(0) == 1;
    p.nodal_force_N.assign(m.nodes_S_m.size(), Eigen::Vector3d::Zero());
    press_top(m, 70.0, p.nodal_force_N);
    const loads::fe::StaticSolution s = loads::fe::solve_static(p);
    mesh_s = m.mesh_seconds;
    solve_s = s.solve_seconds;
    tets = m.tets.size();
    nodes = m.nodes_S_m.size();
    held = p.supports.size();
    reaction_N = s.support_reaction_N.z();
    sag_m = 0;
    for (const auto& u : s.u_m) sag_m = std::min(sag_m, u.z());
  }
  state.counters["mesh_s"] = mesh_s;
  state.counters["solve_s"] = solve_s;
  state.counters["tets"] = static_cast<double>(tets);
  state.counters["nodes"] = static_cast<double>(nodes);
  state.counters["held_nodes"] = static_cast<double>(held);
  state.counters["reaction_N"] = reaction_N;
  state.counters["sag_mm"] = units::m_to_mm(sag_m);
}
BENCHMARK(BM_FeDiscStatic)->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
