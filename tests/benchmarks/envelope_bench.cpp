// Speed of the envelope: the superposition kernel per case on one core, the full sweep (rows
// compressed, link stress) per case, the Simbody quasi-static path it is checked against, and
// 10^6 cases on two threads. Run with ./stewie bench (or stewie_bench --benchmark_filter=Envelope).
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <filesystem>
#include <fmt/format.h>

#include "geometry/units.h"
#include "loads/statics/envelope.h"
#include "loads/statics/quasi_static.h"
#include "tests/test_support.h"

namespace {
using namespace stewie;

// The loads of the reference envelope (studies/examples/envelope.yaml) on fewer poses:
// 5 x 5 x 3 poses x 2 payloads x 200 directions x 16 magnitudes = 480,000 cases, of which the
// 23 poses within the servo travel give 147,200.
loads::EnvelopeCase boost_envelope() {
  loads::EnvelopeCase c;
  c.name = "bench";
  c.roll_rad = {units::deg_to_rad(-10), units::deg_to_rad(10), 5};
  c.pitch_rad = {units::deg_to_rad(-10), units::deg_to_rad(10), 5};
  c.heave_m = {-0.007, 0.007, 3};
  c.directions = loads::fibonacci_sphere(200);
  c.magnitude_g = {1.0, 16.0, 16};
  c.payloads_kg = {0.0, 0.612};
  c.self_check_samples = 0;
  return c;
}

std::string scratch_csv(const char* what) {
  return (std::filesystem::temp_directory_path() / fmt::format("stewie-envelope-bench-{}-{}.csv.gz", getpid(), what)).string();
}

void run(benchmark::State& state, const loads::EnvelopeCase& c) {
  const auto& plant = testing::reference_plant();
  long long cases = 0;
  int skipped = 0;
  for (auto _ : state) {
    const loads::EnvelopeOutcome o = loads::run_envelope(plant, c);
    if (!o.ok()) state.SkipWithError(o.error.c_str());
    cases += o.cases_evaluated;
    skipped = o.poses_skipped;
    benchmark::DoNotOptimize(o.worst_servo.torque_Nm);
  }
  state.counters["cases"] = benchmark::Counter(static_cast<double>(cases) / state.iterations());
  state.counters["cases_per_s"] = benchmark::Counter(static_cast<double>(cases), benchmark::Counter::kIsRate);
  state.counters["poses_skipped"] = skipped;
}

// The kernel alone (no rows, no link stress) on one core.
void BM_EnvelopeKernelOneCore(benchmark::State& state) {
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  loads::EnvelopeCase c = boost_envelope();
  c.write_csv = false;
  c.link_stress = false;
  run(state, c);
}
BENCHMARK(BM_EnvelopeKernelOneCore)->Unit(benchmark::kMillisecond)->UseRealTime();

// Everything a study case does but the self-check: every row compressed and written, and the
// exact worst link stress, on one core.
void BM_EnvelopeFullSweepOneCore(benchmark::State& state) {
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  loads::EnvelopeCase c = boost_envelope();
  c.csv_path = scratch_csv("one");
  run(state, c);
  std::filesystem::remove(c.csv_path);
}
BENCHMARK(BM_EnvelopeFullSweepOneCore)->Unit(benchmark::kMillisecond)->UseRealTime();

// Where a full sweep's time goes: the rows alone (formatting and gzip), the link stress alone.
void BM_EnvelopeRowsOnlyOneCore(benchmark::State& state) {
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  loads::EnvelopeCase c = boost_envelope();
  c.csv_path = scratch_csv("rows");
  c.link_stress = false;
  run(state, c);
  std::filesystem::remove(c.csv_path);
}
BENCHMARK(BM_EnvelopeRowsOnlyOneCore)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EnvelopeLinkStressOnlyOneCore(benchmark::State& state) {
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  loads::EnvelopeCase c = boost_envelope();
  c.write_csv = false;
  run(state, c);
}
BENCHMARK(BM_EnvelopeLinkStressOnlyOneCore)->Unit(benchmark::kMillisecond)->UseRealTime();

// The path the self-check re-solves with: one Simbody quasi-static case (evaluate(), which
// also solves its sizing: three Simbody static solves in all).
void BM_EnvelopeSimbodyPerCase(benchmark::State& state) {
  const auto& plant = testing::reference_plant();
  loads::QuasiStaticCase q;
  q.name = "bench";
  q.gravity_B_mps2 = Eigen::Vector3d(0.3, -0.2, -0.93).normalized() * 12 * units::kStandardGravity_mps2;
  q.payload = dynamics::Payload::point(0.612);
  q.pose.roll_rad = units::deg_to_rad(5);
  q.pose.pitch_rad = units::deg_to_rad(-3);
  q.pose.heave_m = 0.002;
  for (auto _ : state) benchmark::DoNotOptimize(loads::evaluate(plant, q));
  state.counters["cases_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EnvelopeSimbodyPerCase)->Unit(benchmark::kMicrosecond)->UseRealTime();

// 10^6 cases as a study runs them (rows, link stress, the 20-case self-check) on two threads:
// 10 x 10 x 10 poses (all within the servo travel) x 2 payloads x 50 directions x 10 magnitudes.
void BM_EnvelopeMillionCasesTwoThreads(benchmark::State& state) {
  tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
  loads::EnvelopeCase c;
  c.name = "bench-1e6";
  c.roll_rad = {units::deg_to_rad(-4), units::deg_to_rad(4), 10};
  c.pitch_rad = {units::deg_to_rad(-4), units::deg_to_rad(4), 10};
  c.heave_m = {-0.003, 0.003, 10};
  c.directions = loads::fibonacci_sphere(50);
  c.magnitude_g = {1.0, 16.0, 10};
  c.payloads_kg = {0.0, 0.612};
  c.threads = 2;
  c.csv_path = scratch_csv("1e6");
  run(state, c);
  std::filesystem::remove(c.csv_path);
}
BENCHMARK(BM_EnvelopeMillionCasesTwoThreads)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);
}  // namespace
