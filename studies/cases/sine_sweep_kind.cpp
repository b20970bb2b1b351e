// type: sine_sweep: reading the case, and its sections of every report.
#include <fmt/format.h>

#include "geometry/units.h"
#include "loads/vibration/sine_sweep.h"
#include "studies/input/case_reading.h"
#include "studies/cases/case_kind.h"
#include "studies/report/report_format.h"
#include "studies/report/svg_plot.h"

namespace stewie::studies {
namespace {
using loads::SineSweepOutcome;
using nlohmann::json;

const SineSweepOutcome& as_sine(const loads::Outcome& o) { return static_cast<const SineSweepOutcome&>(o); }
std::string csv_name(const loads::Outcome& o) { return case_file(o.name, "curves.csv"); }

class SineSweepKind final : public CaseKind {
 public:
  const char* type() const override { return loads::SineSweepAnalysis::kType; }

  std::vector<const MapSpec*> schema() const override {
    static const MapSpec m = case_spec(loads::SineSweepAnalysis::kType, "Frequency responses to a sinusoidal base acceleration, from the linear model.",
        [] {
          std::vector<KeySpec> k = {load_factor_key(false), rocket_accel_key()};
          for (auto& p : payload_keys()) k.push_back(p);
          k.push_back(pose_key("the pose"));
          k.push_back(factor_of_safety_key());
          k.push_back(required_key("direction", "[x, y, z]", "", "base excitation direction, base frame"));
          k.push_back(required_key("amplitude_g", "[[Hz, g], ...]", "Hz, g", "base acceleration amplitude, log-log between points"));
          k.push_back(required_key("range_Hz", "[low, high]", "Hz", "the sweep (0 < low < high <= 100000)"));
          k.push_back(integer("points_per_decade", 10, 2000, 100, "frequency resolution"));
          return k;
        }());
    return {&m, &pose_spec(), &payload_spec()};
  }

  std::unique_ptr<loads::Analysis> read(const ConfigNode& c, const std::string& name, const CaseDefaults& d) const override {
    loads::SineSweepCase s;
    s.name = name;
    s.base.gravity_B_mps2 = read_apparent_gravity(c, false);
    s.base.payload = read_payload(c);
    s.base.pose = read_pose(c);
    s.base.factor_of_safety = c.schema_number("factor_of_safety", d.factor_of_safety);
    s.direction_B = read_direction(c, "direction");
    s.amplitude_g = read_table(c, "amplitude_g", "[[Hz, g], ...]", 1e-3, 1e3);
    const std::vector<double> r = c.numbers("range_Hz", 2);
    if (!(r[0] > 0 && r[0] < r[1] && r[1] <= 1e5)) c.fail("range_Hz", "[low, high] with 0 < low < high <= 100000");
    s.f_min_Hz = r[0], s.f_max_Hz = r[1];
    s.points_per_decade = static_cast<int>(c.integer_in("points_per_decade", 10, 2000, 100));
    return std::make_unique<loads::SineSweepAnalysis>(s);
  }

  json to_json(const loads::Outcome& o) const override {
    const SineSweepOutcome& r = as_sine(o);
    json c;
    json table = json::array();
    for (const auto& [f, a] : r.input.amplitude_g) table.push_back({f, a});
    c["inputs"] = {{"direction", json_vec(r.input.direction_B)},
                   {"amplitude_g", table},
                   {"range_Hz", {r.input.f_min_Hz, r.input.f_max_Hz}},
                   {"load_factor_g", json_vec(r.input.base.gravity_B_mps2 / units::kStandardGravity_mps2)},
                   {"payload_kg", r.input.base.payload.mass_kg},
                   {"factor_of_safety", r.input.base.factor_of_safety}};
    if (!r.ok()) return c;
    json servos = json::array(), joints = json::array();
    for (int i = 0; i < dynamics::kNumLegs; ++i) {
      servos.push_back({{"name", r.servos[i].name},
                        {"peak_torque_Nm", r.servo_peaks[i].value},
                        {"at_Hz", r.servo_peaks[i].at_Hz},
                        {"static_torque_Nm", r.static_servo_torque_Nm[i]},
                        {"peak_load_Nm", r.servos[i].torque_Nm},
                        {"stall_torque_Nm", r.servos[i].stall_torque_Nm},
                        {"margin", json_number(r.servos[i].margin)},
                        {"gear_peak_torque_Nm", r.gear_peaks[i].value},
                        {"gear_at_Hz", r.gear_peaks[i].at_Hz},
                        {"gear_peak_load_Nm", r.servos[i].gear_torque_Nm},
                        {"gear_strength_Nm", r.servos[i].gear_strength_Nm},
                        {"gear_margin", json_number(r.servos[i].gear_margin)}});
    }
    for (int j = 0; j < dynamics::kNumJoints; ++j) {
      joints.push_back({{"name", r.joint_peaks[j].name},
                        {"peak_force_N", r.joint_peaks[j].value},
                        {"at_Hz", r.joint_peaks[j].at_Hz},
                        {"peak_load_N", r.joint_peak_loads[j].value},
                        {"peak_load_at_Hz", r.joint_peak_loads[j].at_Hz}});
    }
    c["response"] = {{"plate_rel_accel_g", {{"peak", r.plate_peak.value}, {"at_Hz", r.plate_peak.at_Hz}}},
                     {"servos", servos},
                     {"joints", joints}};
    c["curves_csv"] = csv_name(o);
    return c;
  }

  doc::Block summary(const std::vector<const loads::Outcome*>& cases) const override {
    doc::Block b;
    b.heading(2, "Sine sweeps");
    b.paragraph("Steady response to a sinusoidal base acceleration; margins at the static load plus the amplitude.");
    doc::Table t{{"case", "direction", "plate peak (g, relative)", "at (Hz)", "worst servo peak load (N m)", "margin", "result"}, {}};
    for (const loads::Outcome* o : cases) {
      const SineSweepOutcome& c = as_sine(*o);
      if (!c.ok()) {
        t.rows.push_back(error_row({c.name}, c.error, t.header.size()));
        continue;
      }
      const auto& ws = *std::min_element(c.servos.begin(), c.servos.end(), [](const auto& a, const auto& b) { return a.margin < b.margin; });
      t.row({c.name, format_vec(c.input.direction_B), fmt::format("{:.2f}", c.plate_peak.value),
             fmt::format("{:.1f}", c.plate_peak.at_Hz), fmt::format("{:.4f} ({})", ws.torque_Nm, ws.name), margin_text(ws.margin),
             verdict_text(c.pass())});
    }
    b.table(std::move(t));
    return b;
  }

  doc::Block section(const loads::Outcome& o) const override {
    const SineSweepOutcome& c = as_sine(o);
    doc::Block b;
    b.heading(3, c.name);
    if (!c.ok()) return b.paragraph(error_text(c.error));
    b.paragraph(c.headline + ". Curves: " + doc::code(csv_name(o)) + ".");
    b.paragraph("Motor: the servo law's torque (against stall); gear train: the output shaft's, between crank and gears (the "
                "motor's less the rotor's inertia torque; against the gear strength).");
    doc::Table servos{{"servo", "peak amplitude (N m)", "at (Hz)", "static (N m)", "peak load (N m)", "margin",
                       "gear peak amplitude (N m)", "at (Hz)", "gear peak load (N m)", "gear strength (N m)", "gear margin"},
                      {}};
    for (int i = 0; i < dynamics::kNumLegs; ++i) {
      const loads::ServoMargin& s = c.servos[i];
      servos.row({s.name, fmt::format("{:.4f}", c.servo_peaks[i].value), fmt::format("{:.1f}", c.servo_peaks[i].at_Hz),
                  fmt::format("{:.4f}", c.static_servo_torque_Nm[i]), fmt::format("{:.4f}", s.torque_Nm), margin_text(s.margin),
                  fmt::format("{:.4f}", c.gear_peaks[i].value), fmt::format("{:.1f}", c.gear_peaks[i].at_Hz),
                  fmt::format("{:.4f}", s.gear_torque_Nm), fmt::format("{:.3f}", s.gear_strength_Nm), margin_text(s.gear_margin)});
    }
    b.table(std::move(servos));
    doc::Table joints{{"joint", "peak amplitude (N)", "at (Hz)", "peak load (N)"}, {}};
    for (int j = 0; j < dynamics::kNumJoints; ++j) {
      joints.row({c.joint_peaks[j].name, fmt::format("{:.3f}", c.joint_peaks[j].value), fmt::format("{:.1f}", c.joint_peaks[j].at_Hz),
                  fmt::format("{:.3f}", c.joint_peak_loads[j].value)});
    }
    b.table(std::move(joints));
    LinePlot accel = line_plot("Plate acceleration relative to the base, and the input", "frequency (Hz)", "amplitude (g)");
    LinePlot torque = line_plot("Servo torque amplitude: motor (solid) and gear train (dashed)", "frequency (Hz)", "torque (N m)");
    LinePlot force = line_plot("Joint force amplitude", "frequency (Hz)", "force (N)");
    for (LinePlot* p : {&accel, &torque, &force}) p->log_x = p->log_y = true;
    PlotSeries plate, in;
    plate.name = "plate (relative)", in.name = "input", in.dashed = true;
    plate.x = in.x = c.f_Hz;
    plate.y = c.plate_rel_accel_g, in.y = c.input_g;
    accel.series = {plate, in};
    for (int i = 0; i < dynamics::kNumLegs; ++i) {
      PlotSeries s;
      s.name = c.servos[i].name, s.x = c.f_Hz, s.y = c.servo_torque_Nm[i];
      torque.series.push_back(s);
      PlotSeries g;
      g.name = c.servos[i].name + " gears", g.x = c.f_Hz, g.y = c.gear_torque_Nm[i], g.dashed = true;
      torque.series.push_back(g);
    }
    for (int j = 0; j < dynamics::kNumJoints; ++j) {
      if (dynamics::joint_type(j) == dynamics::JointType::kElbow) continue;
      PlotSeries s;
      s.name = dynamics::joint_name(j), s.x = c.f_Hz, s.y = c.joint_force_N[j];
      force.series.push_back(s);
    }
    for (const LinePlot* p : {&accel, &torque, &force}) b.figure(svg_line_plot(*p));
    return b;
  }

  void files(const loads::Outcome& o, ReportFiles& f) const override {
    const SineSweepOutcome& c = as_sine(o);
    if (!c.ok()) return;
    std::string csv = "f_Hz,input_g,plate_rel_accel_g";
    for (int i = 1; i <= dynamics::kNumLegs; ++i) csv += fmt::format(",servo{}_torque_Nm", i);
    for (int i = 1; i <= dynamics::kNumLegs; ++i) csv += fmt::format(",servo{}_gear_torque_Nm", i);
    for (int j = 0; j < dynamics::kNumJoints; ++j) csv += "," + dynamics::joint_name(j) + "_force_N";
    csv += "\n";
    for (std::size_t k = 0; k < c.f_Hz.size(); ++k) {
      csv += fmt::format("{:.6g},{:.6g},{:.6g}", c.f_Hz[k], c.input_g[k], c.plate_rel_accel_g[k]);
      for (int i = 0; i < dynamics::kNumLegs; ++i) csv += fmt::format(",{:.6g}", c.servo_torque_Nm[i][k]);
      for (int i = 0; i < dynamics::kNumLegs; ++i) csv += fmt::format(",{:.6g}", c.gear_torque_Nm[i][k]);
      for (int j = 0; j < dynamics::kNumJoints; ++j) csv += fmt::format(",{:.6g}", c.joint_force_N[j][k]);
      csv += "\n";
    }
    f.add(csv_name(o), csv);
  }
};
}  // namespace

const CaseKind& sine_sweep_kind() {
  static const SineSweepKind kind;
  return kind;
}

}  // namespace stewie::studies
