#include "loads/transient/transient.h"
#include "loads/archive.h"
#include "loads/margins.h"

#include <chrono>
#include <cmath>
#include <fmt/format.h>

#include "dynamics/servo_model.h"
#include "geometry/units.h"

namespace stewie::loads {
namespace {
using Eigen::Vector3d;

// States of a run recomputed by the other plant for the self-check.
constexpr int kSelfCheckSamples = 20;

TransientSample row(const dynamics::SimSample& s) {
  TransientSample r;
  r.t_s = s.t_s;
  r.p_BP_B = s.config.plate.p_BP_B;
  r.rpy_rad = dynamics::rpy_from_rotation(s.config.plate.R_BP);
  r.servo_rad = s.config.servo_rad;
  r.command_rad = s.command_rad;
  r.rate_radps = s.servo_rate_radps;
  r.torque_Nm = s.servo_torque_Nm;
  r.gear_torque_Nm = s.gear_torque_Nm;
  for (int j = 0; j < dynamics::kNumJoints; ++j) r.joint_force_B_N[j] = s.joints[j].force_B_N;
  return r;
}
}  // namespace

double plant_difference(const dynamics::Plant& plant, const dynamics::Payload& payload, const dynamics::SimSample& s) {
  // Simbody's answer at this state.
  const dynamics::DynamicSolution ref = plant.simbody().solve_dynamics(s.config, s.servo_rate_radps, s.command_rad,
                                                                       s.base, payload, Vector3d::Zero());
  // The reduced model's answer at the same state.
  const dynamics::ReducedModel& fast = plant.reduced();
  const dynamics::MovingMasses masses = dynamics::MovingMasses::of(plant.robot(), payload);
  dynamics::PlatePose warm = s.config.plate;
  dynamics::MechanismKinematics k;
  if (!fast.evaluate(masses, s.config.servo_rad, s.servo_rate_radps, &warm, &k)) return INFINITY;
  const Vector3d qdd = fast.accelerations(k, s.base, ref.servo_torque_Nm, Vector3d::Zero());
  const dynamics::JointReactions joints =
      dynamics::solve_reactions(dynamics::JointGeometry::of(fast.kinematics(), k.config),
                                fast.inertial_loads(k, s.base, qdd, Vector3d::Zero()))
          .joints;
  double f_scale = 0.01, df = 0.0;
  for (int j = 0; j < dynamics::kNumJoints; ++j) {
    f_scale = std::max(f_scale, ref.joints[j].force_B_N.norm());
    df = std::max(df, (ref.joints[j].force_B_N - joints[j].force_B_N).norm());
  }
  const double a_scale = std::max(1.0, ref.servo_accel_radps2.cwiseAbs().maxCoeff());
  return std::max((qdd - ref.servo_accel_radps2).cwiseAbs().maxCoeff() / a_scale, df / f_scale);
}

TransientOutcome simulate(const dynamics::Plant& plant, const TransientCase& c, Progress* progress,
                          const std::function<void(const dynamics::SimSample&)>& on_sample) {
  const auto t0 = std::chrono::steady_clock::now();
  TransientOutcome out;
  out.name = c.name;
  out.type = TransientAnalysis::kType;
  out.input = c;
  out.stall_torque_Nm = plant.robot().servo.allowable_torque_Nm();
  out.gear_strength_Nm = plant.robot().servo.gear_strength_Nm;
  auto error = [&](const std::string& why) {
    out.verdict = Verdict::kError;
    out.error = fmt::format("case '{}': {}", c.name, why);
    out.headline = out.error;
    return out;
  };
  const dynamics::Robot& robot = plant.robot();
  const dynamics::KinematicsResult pose = resolve_pose(plant.kinematics(), c.pose);
  if (!pose.ok) return error(pose.error);
  Vector3d step_command = Vector3d::Zero();
  if (c.servo_step) {
    const dynamics::KinematicsResult p = resolve_pose(plant.kinematics(), c.servo_step->pose);
    if (!p.ok) return error("servo_step: " + p.error);
    step_command = p.config.servo_rad;
  }

  dynamics::SimSetup setup;
  setup.payload = c.payload;
  setup.base = c.base;
  setup.initial = pose.config;
  setup.initial_command_rad = pose.config.servo_rad;
  std::unique_ptr<dynamics::Simulator> sim = plant.simulator(c.plant, setup);

  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    TransientServoPeak p;
    p.name = robot.legs[i].name;
    p.min_angle_rad = p.max_angle_rad = pose.config.servo_rad[i];
    out.servo_peaks.push_back(p);
  }
  for (int j = 0; j < dynamics::kNumJoints; ++j) out.joint_peaks.push_back({dynamics::joint_name(j)});
  const long n = std::max<long>(1, std::lround(c.duration_s * c.output_hz));
  const double dt = c.duration_s / n;
  const long check_every = std::max<long>(1, n / kSelfCheckSamples);
  std::vector<dynamics::SimSample> checked;
  bool stepped = false;
  std::string failure;
  out.samples.reserve(n + 1);
  for (long k = 0; k <= n; ++k) {
    const double t = k * dt;
    if (c.servo_step && !stepped && t >= c.servo_step->at_s - 1e-12) {
      // The new command is given at its own time (the servo takes it at the next frame).
      if (sim->time_s() < c.servo_step->at_s && !sim->advance_to(c.servo_step->at_s)) {
        failure = sim->error();
        break;
      }
      sim->set_command(step_command);
      stepped = true;
    }
    if (!sim->advance_to(t)) {
      failure = sim->error();
      break;
    }
    const dynamics::SimSample s = sim->sample();
    out.samples.push_back(row(s));
    if (on_sample) on_sample(s);
    if (k % check_every == 0 || k == n) checked.push_back(s);
    for (int i = 0; i < dynamics::kNumLegs; ++i) {
      TransientServoPeak& p = out.servo_peaks[i];
      if (std::abs(s.servo_torque_Nm[i]) > std::abs(p.torque_Nm)) p.torque_Nm = s.servo_torque_Nm[i], p.at_s = t;
      if (std::abs(s.gear_torque_Nm[i]) > std::abs(p.gear_torque_Nm)) p.gear_torque_Nm = s.gear_torque_Nm[i], p.gear_at_s = t;
      if (s.saturated[i] && k > 0) p.saturated_s += dt;
      p.max_deflection_rad = std::max(p.max_deflection_rad, std::abs(s.config.servo_rad[i] - s.command_rad[i]));
      p.min_angle_rad = std::min(p.min_angle_rad, s.config.servo_rad[i]);
      p.max_angle_rad = std::max(p.max_angle_rad, s.config.servo_rad[i]);
    }
    for (int j = 0; j < dynamics::kNumJoints; ++j) {
      const double f = s.joints[j].force_B_N.norm();
      if (f > out.joint_peaks[j].force_N) out.joint_peaks[j].force_N = f, out.joint_peaks[j].at_s = t;
    }
    if (progress && k % std::max<long>(1, n / 100) == 0) progress->update(static_cast<double>(k) / n);
  }
  out.integrator_steps = sim->steps();
  out.simulated_s = sim->time_s();
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  out.self_check.against = c.plant == dynamics::PlantKind::kFast ? "simbody" : "fast";
  for (const auto& s : checked) {
    out.self_check.worst_relative_difference =
        std::max(out.self_check.worst_relative_difference, plant_difference(plant, c.payload, s));
    ++out.self_check.sampled;
  }
  if (!failure.empty()) return error(failure);

  bool pass = true;
  std::string beyond;
  for (auto& p : out.servo_peaks) {
    p.margin = margin_of_safety(robot.servo.allowable_torque_Nm(), c.factor_of_safety, std::abs(p.torque_Nm));
    p.gear_margin = margin_of_safety(robot.servo.gear_strength_Nm, c.factor_of_safety, std::abs(p.gear_torque_Nm));
    out.governing.consider("servo", p.name, p.margin);
    out.governing.consider("gear", p.name, p.gear_margin);
    p.beyond_travel = p.min_angle_rad < robot.servo.min_angle_rad - 1e-9 || p.max_angle_rad > robot.servo.max_angle_rad + 1e-9;
    if (p.beyond_travel) {
      beyond += fmt::format("; {} swept [{:.1f}, {:.1f}] deg, beyond its travel", p.name, units::rad_to_deg(p.min_angle_rad),
                            units::rad_to_deg(p.max_angle_rad));
    }
    pass = pass && p.margin >= 0.0 && p.gear_margin >= 0.0 && !p.beyond_travel;
  }
  out.verdict = pass ? Verdict::kPass : Verdict::kFail;
  const TransientSample& last = out.samples.back();
  const TransientServoPeak& worst = *std::min_element(out.servo_peaks.begin(), out.servo_peaks.end(),
                                                      [](const auto& a, const auto& b) { return a.margin < b.margin; });
  out.headline = fmt::format(
      "final plate z {:+.3f} mm from start; peak servo {} {:.4f} N m at {:.3f} s (margin {:+.2f}, saturated {:.3f} s); "
      "{:.2f} s simulated in {:.3g} s ({:.0f}x real time, {})",
      units::m_to_mm(last.p_BP_B.z() - pose.config.plate.p_BP_B.z()), worst.name, worst.torque_Nm, worst.at_s, worst.margin,
      worst.saturated_s, out.simulated_s, out.wall_s, out.simulated_s / std::max(out.wall_s, 1e-9),
      dynamics::plant_name(c.plant));
  out.headline += beyond;
  return out;
}

std::unique_ptr<Outcome> TransientAnalysis::run(const RunContext& context) const {
  return std::make_unique<TransientOutcome>(simulate(context.plant(), case_, &context.progress()));
}

// The results another process gets (loads/archive.h).
STEWIE_OUTCOME_FIELDS(TransientOutcome, x.samples, x.servo_peaks, x.joint_peaks, x.self_check, x.stall_torque_Nm, x.integrator_steps, x.simulated_s, x.wall_s, x.gear_strength_Nm)

}  // namespace stewie::loads
