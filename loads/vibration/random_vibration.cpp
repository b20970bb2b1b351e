#include "loads/vibration/random_vibration.h"
#include "loads/archive.h"
#include "loads/margins.h"

#include <fmt/format.h>

#include <cmath>

#include "geometry/units.h"

namespace stewie::loads {
namespace lo = dynamics::linear_output;
namespace {
using units::kPi;
// A mode whose effective mass along the excitation is this fraction of the moving mass is
// dominant enough for Miles' single-mode estimate to be shown.
constexpr double kDominantFraction = 0.1;
}  // namespace

RandomVibrationOutcome random_vibration(const dynamics::Plant& plant, const RandomVibrationCase& c, Progress* progress) {
  RandomVibrationOutcome out;
  out.name = c.name;
  out.type = RandomVibrationAnalysis::kType;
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
  const std::vector<Mode> modes = solve_modes(model);
  out.input_grms = c.psd.grms();
  out.f_Hz = frequency_grid(c.psd.f_min(), c.psd.f_max(), c.points_per_decade, modes);

  // Response spectral densities of every output, |H|^2 S, then their variances (trapezoids in
  // frequency; the grid is fine enough around every mode).
  const int ny = lo::kCount;
  Eigen::VectorXd variance = Eigen::VectorXd::Zero(ny);
  Eigen::VectorXd prev(ny);
  double prev_f = 0.0;
  double plate_along_var = 0.0, prev_along = 0.0;
  for (std::size_t k = 0; k < out.f_Hz.size(); ++k) {
    if (progress && k % 64 == 0) progress->update(static_cast<double>(k) / out.f_Hz.size());
    const double f = out.f_Hz[k];
    const double S_in = c.psd.at(f);  // g^2/Hz
    const Eigen::VectorXcd H = frequency_response(model, e, f) * g0;  // per g of base acceleration
    const Eigen::VectorXd S = H.cwiseAbs2() * S_in;
    const double along = std::norm(H.segment<3>(lo::kPlateAccel).dot(e.a.head<3>().cast<std::complex<double>>())) * S_in;
    if (k > 0) {
      variance += 0.5 * (S + prev) * (f - prev_f);
      plate_along_var += 0.5 * (along + prev_along) * (f - prev_f);
    }
    prev = S, prev_f = f, prev_along = along;
    out.input_g2_per_Hz.push_back(S_in);
    for (int a = 0; a < 3; ++a) out.plate_g2_per_Hz[a].push_back(S[lo::kPlateAccel + a] / (g0 * g0));
    for (int i = 0; i < dynamics::kNumLegs; ++i) out.servo_Nm2_per_Hz[i].push_back(S[lo::kServoTorque + i]);
  }
  for (int a = 0; a < 3; ++a) out.plate_accel_grms[a] = std::sqrt(variance[lo::kPlateAccel + a]) / g0;
  bool pass = true;
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    RandomServo s;
    s.name = robot.legs[i].name;
    s.torque_static_Nm = model.y0[lo::kServoTorque + i];
    s.torque_rms_Nm = std::sqrt(variance[lo::kServoTorque + i]);
    s.torque_3sigma_Nm = 3.0 * s.torque_rms_Nm;
    s.stall_torque_Nm = robot.servo.allowable_torque_Nm();
    s.margin = margin_of_safety(s.stall_torque_Nm, c.base.factor_of_safety, std::abs(s.torque_static_Nm) + s.torque_3sigma_Nm);
    s.gear_torque_rms_Nm = std::sqrt(variance[lo::kGearTorque + i]);
    s.gear_torque_3sigma_Nm = 3.0 * s.gear_torque_rms_Nm;
    s.gear_strength_Nm = robot.servo.gear_strength_Nm;
    s.gear_margin = margin_of_safety(s.gear_strength_Nm, c.base.factor_of_safety,
                                     std::abs(model.y0[lo::kGearTorque + i]) + s.gear_torque_3sigma_Nm);
    out.governing.consider("servo", s.name, s.margin);
    out.governing.consider("gear", s.name, s.gear_margin);
    pass = pass && s.margin >= 0.0 && s.gear_margin >= 0.0;
    out.servos.push_back(s);
  }
  for (int j = 0; j < dynamics::kNumJoints; ++j) {
    RandomJoint jt;
    jt.name = dynamics::joint_name(j);
    jt.force_static_N = model.y0.segment<3>(lo::kJointForce + 3 * j).norm();
    for (int a = 0; a < 3; ++a) jt.force_rms_N[a] = std::sqrt(variance[lo::kJointForce + 3 * j + a]);
    jt.force_3sigma_N = 3.0 * jt.force_rms_N.norm();
    out.joints.push_back(jt);
  }
  // Miles for each dominant mode, beside the full integral along the excitation.
  const double total = dynamics::moving_mass_kg(robot) + c.base.payload.mass_kg;
  const double grms_full = std::sqrt(plate_along_var) / g0;
  for (const Mode& m : modes) {
    const Eigen::Vector3d d = e.a.head<3>();
    // The effective mass along d: (phi' Gamma d)^2.
    const double p = m.phi.dot(model.Gamma.leftCols<3>() * d);
    const double fraction = p * p / total;
    if (fraction < kDominantFraction || m.frequency_Hz < c.psd.f_min() || m.frequency_Hz > c.psd.f_max()) continue;
    MilesCheck mc;
    mc.frequency_Hz = m.frequency_Hz;
    mc.q = 1.0 / (2.0 * m.damping_ratio);
    mc.asd_g2_per_Hz = c.psd.at(m.frequency_Hz);
    mc.effective_mass_fraction = fraction;
    mc.grms_miles = std::sqrt(kPi / 2.0 * mc.frequency_Hz * mc.q * mc.asd_g2_per_Hz);
    mc.grms_full = grms_full;
    mc.ratio = mc.grms_miles / grms_full;
    out.miles.push_back(mc);
  }
  out.verdict = pass ? Verdict::kPass : Verdict::kFail;
  const auto& ws = *std::min_element(out.servos.begin(), out.servos.end(), [](const auto& a, const auto& b) { return a.margin < b.margin; });
  const auto& wg = *std::min_element(out.servos.begin(), out.servos.end(),
                                     [](const auto& a, const auto& b) { return a.gear_margin < b.gear_margin; });
  out.headline = fmt::format("{} {:.2f} Grms in: plate {:.2f} / {:.2f} / {:.2f} Grms; worst servo {} {:.4f} N m 3-sigma "
                             "(margin {:+.2f} at static + 3 sigma); worst gear train {} {:.4f} N m 3-sigma (margin {:+.2f})",
                             c.psd.name(), out.input_grms, out.plate_accel_grms.x(), out.plate_accel_grms.y(),
                             out.plate_accel_grms.z(), ws.name, ws.torque_3sigma_Nm, ws.margin, wg.name,
                             wg.gear_torque_3sigma_Nm, wg.gear_margin);
  return out;
}

std::unique_ptr<Outcome> RandomVibrationAnalysis::run(const RunContext& context) const {
  return std::make_unique<RandomVibrationOutcome>(random_vibration(context.plant(), case_, &context.progress()));
}

// The results another process gets (loads/archive.h).
STEWIE_OUTCOME_FIELDS(RandomVibrationOutcome, x.input_grms, x.plate_accel_grms, x.servos, x.joints, x.miles, x.f_Hz, x.input_g2_per_Hz, x.plate_g2_per_Hz, x.servo_Nm2_per_Hz)

}  // namespace stewie::loads
