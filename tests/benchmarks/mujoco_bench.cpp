// MuJoCo beside stewie's own paths, on the same cases, so the ratios can be read off one run
// (docs/mujoco.md). Run with ./stewie bench (or stewie_bench --benchmark_filter=CrossCheck).
//   quasi-static: the boost case of quasi_static_bench.cpp (12 g, 0.612 kg payload, roll 5 deg,
//     pitch -3 deg), the configuration solved once; per evaluation:
//       BM_CrossCheckQS_MuJoCo       qpos set, mj_forward, the rigid 12 x 12 statics from efc_J
//       BM_CrossCheckQS_MuJoCoNoSolver   the same with mj_fwdPosition + mj_fwdVelocity only
//       BM_CrossCheckQS_FastKernel   static_loads + solve_reactions (reactions.h)
//       BM_CrossCheckQS_Simbody      SimbodyModel::solve_static (the quasi_static case's path)
//   transient: the 60 s transient of plant_bench.cpp (pad, 0.612 kg, a new pose every second),
//     stepped and commanded every 1 ms as BM_FastPlant60sStepOnly / BM_SimbodyPlant60sStepOnly:
//       BM_CrossCheckTransient_MuJoCo/dt_us:D/rk4:I   mj_step, Euler or RK4 at D us, rtf
//   MuJoCo's model leaves out the servos' dead band (docs/mujoco.md); it costs nothing either way.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>

#include "dynamics/reactions.h"
#include "geometry/units.h"
#include "tests/support/mujoco_support.h"
#include "tests/test_support.h"

namespace {
using namespace stewie;

constexpr double kPayload_kg = 0.612;

struct BoostCase {
  dynamics::Configuration config;
  Eigen::Vector3d gravity_B_mps2 = Eigen::Vector3d(0, 0, -12 * units::kStandardGravity_mps2);
  dynamics::Payload payload = dynamics::Payload::point(kPayload_kg);
};
const BoostCase& boost_case() {
  static const BoostCase c = [] {
    BoostCase b;
    b.config = testing::reference_plant().kinematics().inverse(units::deg_to_rad(5), units::deg_to_rad(-3), 0.0).config;
    return b;
  }();
  return c;
}

std::string scratch(const std::string& what) {
  return (std::filesystem::temp_directory_path() / ("stewie-mujoco-bench-" + std::to_string(getpid()) + "-" + what)).string();
}
// The model exported and loaded; the files are scratch (MuJoCo holds the model in memory).
std::unique_ptr<testing::MujocoRobot> load(const dynamics::MjcfOptions& options, const std::string& what) {
  const std::string dir = scratch(what);
  auto mj = std::make_unique<testing::MujocoRobot>(testing::reference_robot(), options, dir);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return mj;
}

void run_mujoco_qs(benchmark::State& state, bool full_forward) {
  const BoostCase& c = boost_case();
  dynamics::MjcfOptions o;
  o.payload = c.payload;
  const auto robot = load(o, "qs");
  testing::MujocoRobot& mj = *robot;
  for (auto _ : state) {
    mj.set_configuration(c.config, false);
    benchmark::DoNotOptimize(mj.solve_rigid_statics(c.gravity_B_mps2, Eigen::Vector3d::Zero(), full_forward));
  }
}
void BM_CrossCheckQS_MuJoCo(benchmark::State& state) { run_mujoco_qs(state, true); }
BENCHMARK(BM_CrossCheckQS_MuJoCo)->Unit(benchmark::kMicrosecond);
void BM_CrossCheckQS_MuJoCoNoSolver(benchmark::State& state) { run_mujoco_qs(state, false); }
BENCHMARK(BM_CrossCheckQS_MuJoCoNoSolver)->Unit(benchmark::kMicrosecond);

void BM_CrossCheckQS_FastKernel(benchmark::State& state) {
  const BoostCase& c = boost_case();
  const dynamics::Plant& plant = testing::reference_plant();
  const dynamics::MovingMasses masses = dynamics::MovingMasses::of(plant.robot(), c.payload);
  for (auto _ : state) {
    const dynamics::BodyPoses poses = plant.kinematics().body_poses(c.config);
    benchmark::DoNotOptimize(
        dynamics::solve_reactions(dynamics::JointGeometry::of(plant.kinematics(), c.config),
                                  dynamics::static_loads(masses, poses, c.gravity_B_mps2, Eigen::Vector3d::Zero())));
  }
}
BENCHMARK(BM_CrossCheckQS_FastKernel)->Unit(benchmark::kMicrosecond);

void BM_CrossCheckQS_Simbody(benchmark::State& state) {
  const BoostCase& c = boost_case();
  const dynamics::Plant& plant = testing::reference_plant();
  dynamics::StaticLoad load;
  load.gravity_B_mps2 = c.gravity_B_mps2;
  load.payload = c.payload;
  for (auto _ : state) benchmark::DoNotOptimize(plant.simbody().solve_static(c.config, load));
}
BENCHMARK(BM_CrossCheckQS_Simbody)->Unit(benchmark::kMicrosecond);

// plant_bench.cpp's transient in MuJoCo: the same commands (a new reachable pose every second),
// held as ctrl; stepped at dt, 1 ms of simulated time per outer step.
void BM_CrossCheckTransient_MuJoCo(benchmark::State& state) {
  const double dt = units::us_to_s(static_cast<double>(state.range(0)));
  const dynamics::Kinematics& kin = testing::reference_plant().kinematics();
  std::vector<Eigen::Vector3d> commands;
  for (int k = 0; k < 60; ++k) {
    const double roll = units::deg_to_rad(6.0 * std::sin(0.7 * k)), pitch = units::deg_to_rad(6.0 * std::cos(1.3 * k));
    commands.push_back(kin.inverse(roll, pitch, 0.004 * std::sin(2.1 * k)).config.servo_rad);
  }
  dynamics::MjcfOptions o;
  o.payload = dynamics::Payload::point(kPayload_kg);
  o.timestep_s = dt;
  const auto robot = load(o, "transient");
  testing::MujocoRobot& mj = *robot;
  mjModel* m = mj.model();
  mjData* d = mj.data();
  if (state.range(1)) m->opt.integrator = mjINT_RK4;
  const double duration = 60.0;
  double simulated = 0.0, wall = 0.0;
  long steps = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    mj.set_configuration(kin.inverse(0, 0, 0).config);
    const int per_ms = std::max(1, static_cast<int>(std::lround(1e-3 / dt)));
    for (long i = 0; i < 60000; ++i) {
      const Eigen::Vector3d& cmd = commands[std::min<long>(59, i / 1000)];
      for (int leg = 0; leg < dynamics::kNumLegs; ++leg) d->ctrl[mj.actuator(leg)] = cmd[leg];
      for (int k = 0; k < per_ms; ++k) mj_step(m, d);
      steps += per_ms;
    }
    if (!std::isfinite(d->qpos[0])) state.SkipWithError("MuJoCo diverged");
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    simulated += duration;
  }
  state.counters["rtf"] = simulated / wall;
  state.counters["us_per_step"] = units::s_to_us(wall) / std::max<long>(1, steps);
  state.counters["steps_per_s_sim"] = steps / simulated;
}
// Euler (MuJoCo's default) at 1 ms and 0.2 ms (the export's default step). (RK4 at 0.1 ms, the
// cross-check test's setting, costs 5 times Euler per step: 22 s for this run, too long here.)
BENCHMARK(BM_CrossCheckTransient_MuJoCo)
    ->ArgNames({"dt_us", "rk4"})
    ->Args({1000, 0})
    ->Args({200, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
