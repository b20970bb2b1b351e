#include "loads/flight/tuning.h"
#include "loads/archive.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "geometry/units.h"
#include "loads/loop/controller_config.h"
#include "loads/flight/flight_profile.h"

namespace stewie::loads {
using Eigen::Quaterniond;
using Eigen::Vector3d;

namespace {
constexpr double kG = units::kStandardGravity_mps2;
constexpr double kSettle_s = 1.0;     // filters settle before any test input
constexpr double kZnRecord_s = 4.0;   // after the kick is released
constexpr double kZnStep_m = 0.002;   // Ziegler-Nichols set-point step: 2 mm, a 0.2 rad move of one leg
constexpr double kCcRecord_s = 3.0;
constexpr double kStepAt_s = 3.0;     // closed loop: the base tilts here
constexpr double kStepRamp_s = 0.05;
constexpr double kStepRecord_s = 6.0;
constexpr int kBisections = 10;

// On the pad, level, then (if step_rad != 0) the base rolls by step_rad in kStepRamp_s.
std::shared_ptr<const FlightProfile> pad(double duration_s, double step_rad) {
  std::vector<double> t;
  std::vector<Quaterniond> q;
  std::vector<Vector3d> f;
  for (double s = 0.0; s <= duration_s + 1e-9; s += 5e-3) {
    double angle = 0.0;
    if (step_rad != 0.0 && s > kStepAt_s) angle = step_rad * std::min((s - kStepAt_s) / kStepRamp_s, 1.0);
    t.push_back(s);
    q.emplace_back(Eigen::AngleAxisd(angle, Vector3d::UnitX()));
    f.emplace_back(0.0, 0.0, kG);
  }
  return std::make_shared<const FlightProfile>(FlightProfile::from_attitude("pad", "tuning: pad", t, q, f));
}

SitlConfig sitl_config(const dynamics::Plant& plant, const TuningCase& c, control::ErrorMode mode) {
  SitlConfig sc;
  sc.controller = controller_config_for(plant.robot(), mode);
  sc.payload = c.payload;
  sc.plant = c.plant;
  sc.seed = c.seed;
  return sc;
}

void set_gains(control::ControllerConfig* cfg, int leg, const LegGains& g) {
  cfg->pid[leg].kp = static_cast<float>(g.kp);
  cfg->pid[leg].ki = static_cast<float>(g.ki);
  cfg->pid[leg].kd = static_cast<float>(g.kd);
}

// Runs to t_end, calling `each(t, output)` after every control step (every 5 ms).
template <class F>
bool run_until(Sitl& sitl, double t_end, F each) {
  while (sitl.time_s() < t_end - 1e-9) {
    if (!sitl.tick()) return false;
    if (sitl.tick_count() % 5 == 0) {
      const control::ControlOutput* o = sitl.controller_output();
      if (o) each(sitl.time_s(), *o);
    }
  }
  return true;
}

// Amplitude of the swings in [a, b) of a sampled signal: the mean |extremum - mean| there.
double swing(const std::vector<double>& t, const std::vector<double>& y, double a, double b) {
  double mean = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= a && t[k] < b) mean += y[k], ++n;
  if (n < 3) return 0.0;
  mean /= n;
  double peak = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= a && t[k] < b) peak = std::max(peak, std::abs(y[k] - mean));
  return peak;
}

// Mean spacing of successive maxima above the mean over [a, b).
double period(const std::vector<double>& t, const std::vector<double>& y, double a, double b) {
  double mean = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= a && t[k] < b) mean += y[k], ++n;
  if (n < 5) return 0.0;
  mean /= n;
  // Upward crossings of the mean (with a little hysteresis against noise).
  const double amp = swing(t, y, a, b);
  std::vector<double> ups;
  bool below = true;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] < a || t[k] >= b) continue;
    if (below && y[k] > mean + 0.2 * amp) ups.push_back(t[k]), below = false;
    else if (!below && y[k] < mean - 0.2 * amp) below = true;
  }
  if (ups.size() < 2) return 0.0;
  return (ups.back() - ups.front()) / static_cast<double>(ups.size() - 1);
}

struct ZnTrial {
  bool sustained = false;
  double period_s = 0.0;
  bool ok = true;
  std::string why;
};

// Proportional only on `leg`, the others held at home, tracking a fixed set-point (the paper
// tuned each leg to a set-point, "Z_o = 10", not to the median): a set-point step, then does
// the swing last?
ZnTrial zn_trial(const dynamics::Plant& plant, const TuningCase& c, int leg, double kp) {
  SitlConfig sc = sitl_config(plant, c, control::ErrorMode::kSigned);
  for (int j = 0; j < dynamics::kNumLegs; ++j) set_gains(&sc.controller, j, {});
  set_gains(&sc.controller, leg, {kp, 0.0, 0.0});
  const double level_z = sc.controller.geometry.z_BT_m + sc.controller.geometry.ball_T[leg].z;
  const double end = kSettle_s + kZnRecord_s;
  ZnTrial out;
  Sitl sitl(plant, pad(end + 0.1, 0.0)->base_motion(), sc);
  for (int j = 0; j < dynamics::kNumLegs; ++j)
    if (j != leg) sitl.set_manual(j, 0.0);
  sitl.set_setpoint_override(level_z);
  std::vector<double> t, e;
  auto record = [&](double time, const control::ControlOutput& o) {
    if (time >= kSettle_s) t.push_back(time), e.push_back(o.setpoint_z_m - o.ball_z_m[leg]);
  };
  bool ok = run_until(sitl, kSettle_s, record);
  sitl.set_setpoint_override(level_z + kZnStep_m);
  ok = ok && run_until(sitl, end, record);
  if (!ok) {
    // The plant leaving its workspace is as unstable as a loop gets.
    out.sustained = true;
    out.ok = false;
    out.why = sitl.error();
    return out;
  }
  const double first = swing(t, e, kSettle_s + 0.1, kSettle_s + 1.1), last = swing(t, e, end - 1.5, end);
  out.period_s = period(t, e, end - 2.5, end);
  // Sustained: an oscillation (it crosses its mean, well above the sensors' noise) that keeps
  // most of its early swing. Above the ultimate gain the swing grows into the servos' speed and
  // travel limits and settles as a limit cycle a little below its first overshoot (0.8 of it
  // at 10^4 rad/m); below it, it dies within a second (under 0.2). 0.7 splits the two.
  out.sustained = out.period_s > 0.0 && last > 0.1 * kZnStep_m && last >= 0.7 * first;
  return out;
}

LegIdentification ziegler_nichols(const dynamics::Plant& plant, const TuningCase& c, int leg) {
  LegIdentification id;
  id.leg = plant.robot().legs[leg].name;
  double lo = 1.0, hi = 1e4;  // rad/m
  if (zn_trial(plant, c, leg, lo).sustained || !zn_trial(plant, c, leg, hi).sustained) {
    id.ok = false;
    id.why = "no ultimate gain between 1 and 10^4 rad/m";
    return id;
  }
  ZnTrial at_hi = zn_trial(plant, c, leg, hi);
  for (int i = 0; i < kBisections; ++i) {
    const double mid = std::sqrt(lo * hi);
    const ZnTrial trial = zn_trial(plant, c, leg, mid);
    if (trial.sustained) hi = mid, at_hi = trial;
    else lo = mid;
  }
  id.ku = std::sqrt(lo * hi);
  id.tu_s = at_hi.period_s;
  if (!(id.tu_s > 0.0)) {
    id.ok = false;
    id.why = "no clear period at the ultimate gain";
    return id;
  }
  // The paper's rule (Table 5, PID row).
  id.gains.kp = id.ku / 1.7;
  id.gains.ki = id.gains.kp / (id.tu_s / 2.0);
  id.gains.kd = id.gains.kp * (id.tu_s / 8.0);
  return id;
}

LegIdentification cohen_coon(const dynamics::Plant& plant, const TuningCase& c, int leg) {
  LegIdentification id;
  id.leg = plant.robot().legs[leg].name;
  SitlConfig sc = sitl_config(plant, c, control::ErrorMode::kSigned);
  for (int j = 0; j < dynamics::kNumLegs; ++j) set_gains(&sc.controller, j, {});
  const double end = kSettle_s + kCcRecord_s;
  Sitl sitl(plant, pad(end + 0.1, 0.0)->base_motion(), sc);
  for (int j = 0; j < dynamics::kNumLegs; ++j) sitl.set_manual(j, 0.0);
  // The process variable: the leg's ball height as the firmware estimates it, Z_p.
  std::vector<double> t, y;
  auto record = [&](double time, const control::ControlOutput& o) {
    t.push_back(time);
    y.push_back(o.ball_z_m[leg]);
  };
  // The step is commanded mid-frame; the firmware's next 20 ms servo frame carries it, so the
  // fit sees the same output delay the closed loop has.
  const double step_at = kSettle_s + 0.01;
  bool ok = run_until(sitl, step_at, record);
  sitl.set_manual(leg, c.open_loop_step_rad);
  ok = ok && run_until(sitl, end, record);
  if (!ok) {
    id.ok = false;
    id.why = sitl.error();
    return id;
  }
  double y0 = 0.0, y1 = 0.0;
  int n0 = 0, n1 = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] >= kSettle_s - 0.5 && t[k] < step_at) y0 += y[k], ++n0;
    if (t[k] >= end - 0.5) y1 += y[k], ++n1;
  }
  y0 /= std::max(n0, 1);
  y1 /= std::max(n1, 1);
  const double dy = y1 - y0;
  id.k = dy / c.open_loop_step_rad;
  // The two points of the paper's fit, on a 3-sample running mean against the IMU noise.
  // The times the response crosses a fraction of its change, from the step, interpolated
  // between the firmware's 5 ms estimates.
  auto crossing = [&](double fraction) {
    for (std::size_t k = 1; k < t.size(); ++k) {
      if (t[k] <= step_at) continue;
      const double a = (y[k - 1] - y0) / dy, b = (y[k] - y0) / dy;
      if (b >= fraction) return (t[k - 1] + (fraction - a) / (b - a) * (t[k] - t[k - 1])) - step_at;
    }
    return std::nan("");
  };
  id.t1_s = crossing(0.283);
  id.t2_s = crossing(0.632);
  if (!(std::abs(dy) > 1e-6) || !std::isfinite(id.t1_s) || !std::isfinite(id.t2_s)) {
    id.ok = false;
    id.why = "the ball height did not respond to the servo step";
    return id;
  }
  id.tau_m_s = 1.5 * (id.t2_s - id.t1_s);
  id.tau_d_s = id.t2_s - id.tau_m_s;
  if (!(id.tau_d_s > 0.0)) {
    id.ok = false;
    id.why = fmt::format("no dead time in the fit (tau_d = {:.4f} s): the Cohen-Coon rule needs one", id.tau_d_s);
    return id;
  }
  // Cohen-Coon, PID (Cohen and Coon 1953; the paper's Table 7 prints the P row's gain here).
  const double r = id.tau_d_s / id.tau_m_s;
  id.gains.kp = (1.0 / id.k) * (id.tau_m_s / id.tau_d_s) * (4.0 / 3.0 + r / 4.0);
  const double ti = id.tau_d_s * (32.0 + 6.0 * r) / (13.0 + 8.0 * r);
  const double td = id.tau_d_s * 4.0 / (11.0 + 2.0 * r);
  id.gains.ki = id.gains.kp / ti;
  id.gains.kd = id.gains.kp * td;
  return id;
}

StepResponse step_response(const dynamics::Plant& plant, const TuningCase& c, const std::string& label,
                           const std::vector<LegGains>& gains, control::ErrorMode mode) {
  StepResponse r;
  r.label = label;
  r.gains = gains;
  r.mode = mode;
  SitlConfig sc = sitl_config(plant, c, mode);
  for (int j = 0; j < dynamics::kNumLegs && j < static_cast<int>(gains.size()); ++j) set_gains(&sc.controller, j, gains[j]);
  const double step = units::deg_to_rad(c.step_deg), end = kStepAt_s + kStepRecord_s;
  const auto profile = pad(end + 0.1, step);
  Sitl sitl(plant, profile->base_motion(), sc);
  bool ok = true;
  while (ok && sitl.time_s() < end - 1e-9) {
    ok = sitl.tick();
    if (!ok || sitl.tick_count() % 5 != 0) continue;
    const double t = sitl.time_s();
    const dynamics::SimSample& s = sitl.motion();
    const Vector3d n = profile->q_WB(t) * s.config.plate.R_BP.col(2);
    r.t_s.push_back(t);
    r.tilt_rad.push_back(std::atan2(-n.y(), n.z()));  // about x, the step's axis
    for (int i = 0; i < dynamics::kNumLegs; ++i) r.peak_servo_torque_Nm = std::max(r.peak_servo_torque_Nm, std::abs(s.servo_torque_Nm[i]));
  }
  r.saturated_steps = sitl.fault_counters().output_saturated;
  if (!ok) {
    r.settled = false;
    r.settling_s = INFINITY;
    r.overshoot = INFINITY;
    return r;
  }
  // The plate should come back to where it held before the step (its level, biases and all).
  double before = 0.0, fin = 0.0;
  int nb = 0, n = 0;
  for (std::size_t k = 0; k < r.t_s.size(); ++k) {
    if (r.t_s[k] >= kStepAt_s - 1.0 && r.t_s[k] < kStepAt_s) before += r.tilt_rad[k], ++nb;
    if (r.t_s[k] >= end - 1.0) fin += r.tilt_rad[k], ++n;
  }
  before /= std::max(nb, 1);
  r.final_tilt_rad = fin / std::max(n, 1);
  const double band = c.settle_band * std::abs(step);
  double last_out = kStepAt_s, worst_past = 0.0;
  for (std::size_t k = 0; k < r.t_s.size(); ++k) {
    if (r.t_s[k] < kStepAt_s) continue;
    const double d = r.tilt_rad[k] - before;
    if (std::abs(d) > band) last_out = r.t_s[k];
    // The step tilts the plate by +step; going past the level it held is d < 0.
    worst_past = std::max(worst_past, -d * (step > 0 ? 1.0 : -1.0));
  }
  r.overshoot = worst_past / std::abs(step);
  r.settled = last_out < end - 0.5;
  r.settling_s = r.settled ? last_out - kStepAt_s : INFINITY;
  return r;
}
}  // namespace

const PaperTuningRow* paper_ziegler_nichols() {
  static const PaperTuningRow rows[3] = {{6.63, 0.24, 3.98, 0.12, 0.03}, {4.65, 0.24, 2.79, 0.10, 0.03}, {7.92, 0.16, 4.75, 0.08, 0.02}};
  return rows;
}

const PaperCohenCoonRow* paper_cohen_coon() {
  static const PaperCohenCoonRow rows[3] = {
      {2.9, 0.07, 0.47, 2.85, 0.43, 0.08}, {3.92, 0.03, 0.37, 2.15, 0.25, 0.06}, {1.71, 0.05, 0.55, 4.58, 0.55, 0.05}};
  return rows;
}

TuningOutcome tune(const dynamics::Plant& plant, const TuningCase& c, Progress* progress) {
  const auto wall0 = std::chrono::steady_clock::now();
  TuningOutcome out;
  out.name = c.name;
  out.type = TuningAnalysis::kType;
  out.input = c;
  const int total = static_cast<int>(c.methods.size()) + 2;
  int done = 0;
  auto tick = [&] {
    if (progress) progress->update(static_cast<double>(++done) / total);
  };
  try {
    for (const std::string& method : c.methods) {
      TuningMethodResult m;
      m.method = method;
      std::vector<LegGains> gains;
      for (int leg = 0; leg < dynamics::kNumLegs; ++leg) {
        LegIdentification id;
        if (method == "ziegler_nichols") {
          id = ziegler_nichols(plant, c, leg);
        } else if (method == "cohen_coon") {
          id = cohen_coon(plant, c, leg);
        } else {
          id.leg = plant.robot().legs[leg].name;
          id.gains.kp = 0.5 / kPaperGainPerSi;  // the paper's Kp = Ki = 0.5, Kd = 0 (deg/mm)
          id.gains.ki = 0.5 / kPaperGainPerSi;
        }
        gains.push_back(id.gains);
        m.legs.push_back(id);
      }
      const bool identified = std::all_of(m.legs.begin(), m.legs.end(), [](const LegIdentification& l) { return l.ok; });
      if (identified) m.step = step_response(plant, c, method, gains, control::ErrorMode::kSigned);
      else m.step.label = method, m.step.settled = false, m.step.settling_s = INFINITY;
      out.methods.push_back(std::move(m));
      tick();
    }
    // The paper's |E| against the signed error, with the firmware's own gains.
    const control::ControllerConfig fw = controller_config_for(plant.robot());
    std::vector<LegGains> fw_gains;
    for (int j = 0; j < dynamics::kNumLegs; ++j) fw_gains.push_back({fw.pid[j].kp, fw.pid[j].ki, fw.pid[j].kd});
    out.signed_error = step_response(plant, c, "firmware, signed E", fw_gains, control::ErrorMode::kSigned);
    tick();
    out.paper_error = step_response(plant, c, "firmware, paper abs(E)", fw_gains, control::ErrorMode::kPaper);
    tick();
  } catch (const std::exception& e) {
    out.verdict = Verdict::kError;
    out.error = fmt::format("case '{}': {}", c.name, e.what());
    out.headline = out.error;
    return out;
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  // Pass: every method's gains settle the step. The governing margin is the settling time's
  // share of the record left over (negative: never settled).
  bool pass = true;
  for (const TuningMethodResult& m : out.methods) {
    const double margin = m.step.settled ? 1.0 - m.step.settling_s / kStepRecord_s : -1.0;
    out.governing.consider("settling", m.method, margin);
    pass = pass && m.step.settled;
  }
  out.verdict = pass ? Verdict::kPass : Verdict::kFail;
  std::string s;
  for (const TuningMethodResult& m : out.methods) {
    s += fmt::format("{}{}: {}", s.empty() ? "" : "; ", m.method,
                     m.step.settled ? fmt::format("overshoot {:.0f} %, settles in {:.2f} s", 100 * m.step.overshoot, m.step.settling_s)
                                    : std::string("does not settle"));
  }
  out.headline = fmt::format("{}; the paper's abs(E) ends {:.2f} deg from level, the signed E {:.2f} deg ({:.1f} s)", s,
                             units::rad_to_deg(out.paper_error.final_tilt_rad), units::rad_to_deg(out.signed_error.final_tilt_rad),
                             out.wall_s);
  return out;
}

std::unique_ptr<Outcome> TuningAnalysis::run(const RunContext& context) const {
  return std::make_unique<TuningOutcome>(tune(context.plant(), case_, &context.progress()));
}

// The results another process gets (loads/archive.h).
STEWIE_OUTCOME_FIELDS(TuningOutcome, x.methods, x.paper_error, x.signed_error, x.wall_s)

}  // namespace stewie::loads
