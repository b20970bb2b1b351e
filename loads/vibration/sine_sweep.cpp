#include "loads/vibration/sine_sweep.h"
#include "loads/archive.h"
#include "loads/margins.h"

#include <fmt/format.h>

#include <cmath>

#include "geometry/units.h"

namespace stewie::loads {
namespace lo = dynamics::linear_output;

double sweep_amplitude_g(const std::vector<std::pair<double, double>>& t, double f) {
  if (f <= t.front().first) return t.front().second;
  if (f >= t.back().first) return t.back().second;
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (f <= t[i].first) {
      const auto& [f1, a1] = t[i - 1];
      const auto& [f2, a2] = t[i];
      return a1 * std::pow(a2 / a1, std::log(f / f1) / std::log(f2 / f1));
    }
  }
  return t.back().second;
}

SineSweepOutcome sine_sweep(const dynamics::Plant& plant, const SineSweepCase& c, Progress* progress) {
  SineSweepOutcome out;
  out.name = c.name;
  out.type = SineSweepAnalysis::kType;
  out.input = c;
  const dynamics::LinearModel model = linearize_case(plant, c.base);
  if (!model.ok) {
    out.verdict = Verdict::kError;
    out.error = fmt::format("case '{}': {}", c.name, model.error);
    out.headline = out.error;
    return out;
  }
  const dynamics::Robot& robot = plant.robot();
  const Excitation e = Excitation::translation(c.direction_B);
  const double g0 = units::kStandardGravity_mps2;
  out.f_Hz = frequency_grid(c.f_min_Hz, c.f_max_Hz, c.points_per_decade, solve_modes(model));
  std::vector<double> worst_servo(dynamics::kNumLegs, 0.0), worst_servo_f(dynamics::kNumLegs, 0.0);
  std::vector<double> worst_gear(dynamics::kNumLegs, 0.0);
  out.joint_peak_loads.resize(dynamics::kNumJoints);
  for (int j = 0; j < dynamics::kNumJoints; ++j) out.joint_peak_loads[j].name = dynamics::joint_name(j);
  for (int i = 0; i < dynamics::kNumLegs; ++i) out.static_servo_torque_Nm.push_back(model.y0[lo::kServoTorque + i]);
  for (const double f : out.f_Hz) {
    if (progress && out.input_g.size() % 64 == 0) progress->update(static_cast<double>(out.input_g.size()) / out.f_Hz.size());
    const double a_g = sweep_amplitude_g(c.amplitude_g, f);
    const Eigen::VectorXcd y = frequency_response(model, e, f) * (a_g * g0);
    out.input_g.push_back(a_g);
    // Relative to the base: the absolute acceleration less the base's own.
    const Eigen::Vector3cd rel = y.segment<3>(lo::kPlateAccel) - (a_g * g0) * e.a.head<3>().cast<std::complex<double>>();
    out.plate_rel_accel_g.push_back(rel.norm() / g0);
    for (int i = 0; i < dynamics::kNumLegs; ++i) {
      const double amp = std::abs(y[lo::kServoTorque + i]);
      out.servo_torque_Nm[i].push_back(amp);
      const double total = std::abs(model.y0[lo::kServoTorque + i]) + amp;
      if (total > worst_servo[i]) worst_servo[i] = total, worst_servo_f[i] = f;
      const double gear_amp = std::abs(y[lo::kGearTorque + i]);
      out.gear_torque_Nm[i].push_back(gear_amp);
      worst_gear[i] = std::max(worst_gear[i], std::abs(model.y0[lo::kGearTorque + i]) + gear_amp);
    }
    for (int j = 0; j < dynamics::kNumJoints; ++j) {
      const Eigen::Vector3cd F1 = y.segment<3>(lo::kJointForce + 3 * j);
      out.joint_force_N[j].push_back(F1.norm());
      const double peak = peak_magnitude(model.y0.segment<3>(lo::kJointForce + 3 * j), F1);
      if (peak > out.joint_peak_loads[j].value) out.joint_peak_loads[j].value = peak, out.joint_peak_loads[j].at_Hz = f;
    }
  }
  auto peak_of = [&](const std::string& name, const std::vector<double>& v) {
    SweepPeak p;
    p.name = name;
    for (std::size_t k = 0; k < v.size(); ++k)
      if (v[k] > p.value) p.value = v[k], p.at_Hz = out.f_Hz[k];
    return p;
  };
  out.plate_peak = peak_of("plate", out.plate_rel_accel_g);
  bool pass = true;
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    out.servo_peaks.push_back(peak_of(robot.legs[i].name, out.servo_torque_Nm[i]));
    out.gear_peaks.push_back(peak_of(robot.legs[i].name, out.gear_torque_Nm[i]));
    ServoMargin s;
    s.name = robot.legs[i].name;
    s.torque_Nm = worst_servo[i];
    s.stall_torque_Nm = robot.servo.allowable_torque_Nm();
    s.margin = margin_of_safety(s.stall_torque_Nm, c.base.factor_of_safety, s.torque_Nm);
    set_gear_margin(&s, robot.servo.gear_strength_Nm, c.base.factor_of_safety, worst_gear[i]);
    out.governing.consider("servo", s.name, s.margin);
    out.governing.consider("gear", s.name, s.gear_margin);
    pass = pass && s.margin >= 0.0 && s.gear_margin >= 0.0;
    out.servos.push_back(s);
  }
  for (int j = 0; j < dynamics::kNumJoints; ++j) out.joint_peaks.push_back(peak_of(dynamics::joint_name(j), out.joint_force_N[j]));
  out.verdict = pass ? Verdict::kPass : Verdict::kFail;
  const auto& ws = *std::min_element(out.servos.begin(), out.servos.end(), [](const auto& a, const auto& b) { return a.margin < b.margin; });
  out.headline = fmt::format("plate peak {:.2f} g relative at {:.1f} Hz; worst servo {} {:.4f} N m peak load (margin {:+.2f}) at {:.1f} Hz",
                             out.plate_peak.value, out.plate_peak.at_Hz, ws.name, ws.torque_Nm, ws.margin,
                             worst_servo_f[&ws - out.servos.data()]);
  return out;
}

std::unique_ptr<Outcome> SineSweepAnalysis::run(const RunContext& context) const {
  return std::make_unique<SineSweepOutcome>(sine_sweep(context.plant(), case_, &context.progress()));
}

// The results another process gets (loads/archive.h).
STEWIE_OUTCOME_FIELDS(SineSweepOutcome, x.f_Hz, x.input_g, x.plate_rel_accel_g, x.servo_torque_Nm, x.joint_force_N, x.plate_peak, x.servo_peaks, x.joint_peaks, x.servos, x.joint_peak_loads, x.static_servo_torque_Nm, x.gear_torque_Nm, x.gear_peaks)

}  // namespace stewie::loads
