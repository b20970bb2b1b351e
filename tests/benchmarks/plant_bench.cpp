// Speed of the plants, side by side on the same 60 s transient with servo dynamics: STEWIE on
// the pad with its 0.612 kg payload, the servos commanded to a new pose every second (tilts of
// up to 6 deg and heaves of up to 4 mm). Run with ./stewie bench. Counters: rtf (simulated /
// wall time), us_per_step (wall time per integrator step), steps_per_s_sim.
#include <benchmark/benchmark.h>

#include <chrono>

#include "geometry/units.h"
#include "loads/transient/transient.h"
#include "tests/test_support.h"

namespace {
using namespace stewie;

// Advances in 1 ms steps (commands may change at any of them); every `sample_every` steps it
// takes a full output sample (pose, rates, torques, all nine joint reactions); 0: never.
void run_plant(benchmark::State& state, dynamics::PlantKind kind, int sample_every) {
  const double output_hz = 1000.0;
  const dynamics::Plant& plant = testing::reference_plant();
  const dynamics::Kinematics& kin = plant.kinematics();
  const double duration = 60.0;
  // Commands: a new reachable pose every second.
  std::vector<Eigen::Vector3d> commands;
  for (int k = 0; k < 60; ++k) {
    const double roll = units::deg_to_rad(6.0 * std::sin(0.7 * k)), pitch = units::deg_to_rad(6.0 * std::cos(1.3 * k));
    commands.push_back(kin.inverse(roll, pitch, 0.004 * std::sin(2.1 * k)).config.servo_rad);
  }
  double simulated = 0.0, wall = 0.0;
  long steps = 0;
  for (auto _ : state) {
    dynamics::SimSetup setup;
    setup.payload = dynamics::Payload::point(0.612);
    setup.base = std::make_shared<const dynamics::BaseMotion>(
        dynamics::BaseMotion::constant(Eigen::Vector3d(0, 0, units::kStandardGravity_mps2)));
    setup.initial = kin.inverse(0, 0, 0).config;
    setup.initial_command_rad = setup.initial.servo_rad;
    const auto t0 = std::chrono::steady_clock::now();
    auto sim = plant.simulator(kind, setup);
    const long n = static_cast<long>(duration * output_hz);
    for (long i = 1; i <= n; ++i) {
      const double t = i / output_hz;
      if (!sim->advance_to(t)) state.SkipWithError(sim->error().c_str());
      if (sample_every > 0 && i % sample_every == 0) benchmark::DoNotOptimize(sim->sample());
      const int k = static_cast<int>(t);
      if (k < 60) sim->set_command(commands[k]);
    }
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    simulated += duration;
    steps += sim->steps();
  }
  state.counters["rtf"] = simulated / wall;
  state.counters["us_per_step"] = units::s_to_us(wall) / std::max<long>(1, steps);
  state.counters["steps_per_s_sim"] = steps / simulated;
}

// The plant alone, stepped every 1 ms as a controller would (as MuJoCo's mj_step is timed).
void BM_FastPlant60sStepOnly(benchmark::State& state) { run_plant(state, dynamics::PlantKind::kFast, 0); }
BENCHMARK(BM_FastPlant60sStepOnly)->Unit(benchmark::kMillisecond)->Iterations(3);
// With a full output sample every 10 ms, and every 1 ms (a transient case's default output).
void BM_FastPlant60sOutput100Hz(benchmark::State& state) { run_plant(state, dynamics::PlantKind::kFast, 10); }
BENCHMARK(BM_FastPlant60sOutput100Hz)->Unit(benchmark::kMillisecond)->Iterations(3);
void BM_FastPlant60sOutput1kHz(benchmark::State& state) { run_plant(state, dynamics::PlantKind::kFast, 1); }
BENCHMARK(BM_FastPlant60sOutput1kHz)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_SimbodyPlant60sStepOnly(benchmark::State& state) { run_plant(state, dynamics::PlantKind::kSimbody, 0); }
BENCHMARK(BM_SimbodyPlant60sStepOnly)->Unit(benchmark::kMillisecond)->Iterations(1);
void BM_SimbodyPlant60sOutput1kHz(benchmark::State& state) { run_plant(state, dynamics::PlantKind::kSimbody, 1); }
BENCHMARK(BM_SimbodyPlant60sOutput1kHz)->Unit(benchmark::kMillisecond)->Iterations(1);

// The pieces of the fast plant's right-hand side.
void BM_ReducedModelEvaluate(benchmark::State& state) {
  const dynamics::Plant& plant = testing::reference_plant();
  const dynamics::MovingMasses masses = dynamics::MovingMasses::of(plant.robot(), dynamics::Payload::point(0.612));
  const dynamics::Configuration c = plant.kinematics().inverse(0.05, -0.03, 0.001).config;
  dynamics::PlatePose warm = c.plate;
  dynamics::MechanismKinematics k;
  const Eigen::Vector3d qd(0.3, -0.2, 0.1);
  for (auto _ : state) {
    plant.reduced().evaluate(masses, c.servo_rad, qd, &warm, &k);
    benchmark::DoNotOptimize(plant.reduced().accelerations(k, dynamics::BaseState{}, Eigen::Vector3d(0.1, 0.1, 0.1),
                                                           Eigen::Vector3d::Zero()));
  }
}
BENCHMARK(BM_ReducedModelEvaluate)->Unit(benchmark::kMicrosecond);

}  // namespace
