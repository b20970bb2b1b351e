// Speed of the quasi-static path. Run with ./stewie bench.
#include <benchmark/benchmark.h>

#include "geometry/cad_import.h"
#include "geometry/mesh_health.h"
#include "geometry/units.h"
#include "loads/statics/clearance_sweep.h"
#include "loads/statics/quasi_static.h"
#include "tests/test_support.h"

namespace {
using namespace stewie;

loads::QuasiStaticCase boost_case() {
  loads::QuasiStaticCase c;
  c.name = "bench";
  c.gravity_B_mps2 = Eigen::Vector3d(0, 0, -12 * units::kStandardGravity_mps2);
  c.payload = dynamics::Payload::point(0.612);
  c.pose.roll_rad = units::deg_to_rad(5);
  c.pose.pitch_rad = units::deg_to_rad(-3);
  return c;
}

void BM_QuasiStaticCase(benchmark::State& state) {
  const auto& model = testing::reference_plant();
  const auto c = boost_case();
  for (auto _ : state) benchmark::DoNotOptimize(loads::evaluate(model, c));
}
BENCHMARK(BM_QuasiStaticCase)->Unit(benchmark::kMicrosecond);

void BM_InverseKinematics(benchmark::State& state) {
  const auto& kin = testing::reference_plant().kinematics();
  for (auto _ : state) benchmark::DoNotOptimize(kin.inverse(0.05, -0.03, 0.001));
}
BENCHMARK(BM_InverseKinematics)->Unit(benchmark::kMicrosecond);

void BM_ForwardKinematics(benchmark::State& state) {
  const auto& kin = testing::reference_plant().kinematics();
  for (auto _ : state) benchmark::DoNotOptimize(kin.forward(Eigen::Vector3d(0.2, -0.1, 0.05)));
}
BENCHMARK(BM_ForwardKinematics)->Unit(benchmark::kMicrosecond);

void BM_SimbodyStaticSolve(benchmark::State& state) {
  const auto& model = testing::reference_plant();
  const auto config = model.kinematics().inverse(0.05, -0.03, 0.0).config;
  dynamics::StaticLoad load;
  load.gravity_B_mps2 = Eigen::Vector3d(0, 0, -117.7);
  for (auto _ : state) benchmark::DoNotOptimize(model.simbody().solve_static(config, load));
}
BENCHMARK(BM_SimbodyStaticSolve)->Unit(benchmark::kMicrosecond);
void BM_ReadReferenceStep(benchmark::State& state) {
  const std::string path = std::string(STEWIE_SOURCE_DIR) + "/studies/robots/cad/stewie.step";
  for (auto _ : state) benchmark::DoNotOptimize(geometry::read_step(path));
}
BENCHMARK(BM_ReadReferenceStep)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_CheckReferenceMeshes(benchmark::State& state) {
  const auto cad = geometry::read_step(std::string(STEWIE_SOURCE_DIR) + "/studies/robots/cad/stewie.step");
  for (auto _ : state)
    for (const auto& p : cad.parts) benchmark::DoNotOptimize(geometry::check_mesh(p.mesh));
}
BENCHMARK(BM_CheckReferenceMeshes)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_ClearancePerPose(benchmark::State& state) {
  const loads::ClearanceChecker checker(testing::reference_plant().kinematics());
  loads::ClearanceSweepCase c;
  c.name = "bench";
  c.roll_rad = {-0.1, 0.1, 3};
  c.pitch_rad = {-0.1, 0.1, 3};
  for (auto _ : state) benchmark::DoNotOptimize(checker.sweep(c));
  state.counters["poses"] = 9;
}
BENCHMARK(BM_ClearancePerPose)->Unit(benchmark::kMillisecond);
}  // namespace

BENCHMARK_MAIN();
