// type: random_vibration: reading the case, and its sections of every report.
#include <fmt/format.h>

#include "geometry/units.h"
#include "loads/vibration/random_vibration.h"
#include "studies/input/case_reading.h"
#include "studies/cases/case_kind.h"
#include "studies/report/report_format.h"
#include "studies/report/svg_plot.h"

namespace stewie::studies {
namespace {
using loads::RandomVibrationOutcome;
using nlohmann::json;

const RandomVibrationOutcome& as_random(const loads::Outcome& o) { return static_cast<const RandomVibrationOutcome&>(o); }
std::string csv_name(const loads::Outcome& o) { return case_file(o.name, "spectra.csv"); }

loads::Psd read_psd(const ConfigNode& c) {
  const std::vector<std::string> named = {"gevs_qualification", "gevs_acceptance", "gevs_workmanship"};
  if (c.is_scalar("psd")) {
    const std::string n = c.choice("psd", named);
    return n == named[0] ? loads::Psd::gevs_qualification() : n == named[1] ? loads::Psd::gevs_acceptance() : loads::Psd::gevs_workmanship();
  }
  const auto table = read_table(c, "psd", "gevs_qualification, gevs_acceptance, gevs_workmanship, or [[Hz, g^2/Hz], ...]", 1e-12, 1e3);
  if (table.size() < 2) c.fail("psd", "at least two breakpoints [[Hz, g^2/Hz], ...]");
  return loads::Psd(table, "table");
}

class RandomVibrationKind final : public CaseKind {
 public:
  const char* type() const override { return loads::RandomVibrationAnalysis::kType; }

  std::vector<const MapSpec*> schema() const override {
    static const MapSpec m = case_spec(loads::RandomVibrationAnalysis::kType, "Response PSDs, RMS and 3-sigma loads under a random base acceleration.",
        [] {
          std::vector<KeySpec> k = {load_factor_key(false), rocket_accel_key()};
          for (auto& p : payload_keys()) k.push_back(p);
          k.push_back(pose_key("the pose"));
          k.push_back(factor_of_safety_key());
          k.push_back(required_key("direction", "[x, y, z]", "", "base excitation direction, base frame"));
          k.push_back(required_key("psd", "gevs_qualification | gevs_acceptance | gevs_workmanship | [[Hz, g^2/Hz], ...]", "",
                                   "the input spectrum (GSFC-STD-7000 levels built in)"));
          k.push_back(integer("points_per_decade", 20, 5000, 200, "frequency resolution"));
          return k;
        }());
    return {&m, &pose_spec(), &payload_spec()};
  }

  std::unique_ptr<loads::Analysis> read(const ConfigNode& c, const std::string& name, const CaseDefaults& d) const override {
    loads::RandomVibrationCase r;
    r.name = name;
    r.base.gravity_B_mps2 = read_apparent_gravity(c, false);
    r.base.payload = read_payload(c);
    r.base.pose = read_pose(c);
    r.base.factor_of_safety = c.schema_number("factor_of_safety", d.factor_of_safety);
    r.direction_B = read_direction(c, "direction");
    r.psd = read_psd(c);
    // GEVS qualification is 14.1 Grms; past 50 Grms a spectrum is rarely real (g^2/Hz typed for
    // (m/s^2)^2/Hz is 96 times too large).
    if (r.psd.grms() > 50.0) {
      c.warn("psd", fmt::format("{:.3g} Grms of input: past 50 Grms (GEVS qualification is 14.1), check the spectrum's "
                                "units are g^2/Hz",
                                r.psd.grms()));
    }
    r.points_per_decade = static_cast<int>(c.integer_in("points_per_decade", 20, 5000, 200));
    return std::make_unique<loads::RandomVibrationAnalysis>(r);
  }

  json to_json(const loads::Outcome& o) const override {
    const RandomVibrationOutcome& r = as_random(o);
    json c;
    json points = json::array();
    for (const auto& [f, s] : r.input.psd.points()) points.push_back({f, s});
    c["inputs"] = {{"direction", json_vec(r.input.direction_B)},
                   {"psd", {{"name", r.input.psd.name()}, {"points_g2_per_Hz", points}}},
                   {"load_factor_g", json_vec(r.input.base.gravity_B_mps2 / units::kStandardGravity_mps2)},
                   {"payload_kg", r.input.base.payload.mass_kg},
                   {"factor_of_safety", r.input.base.factor_of_safety}};
    c["input_grms"] = r.input_grms;
    if (!r.ok()) return c;
    json servos = json::array(), joints = json::array(), miles = json::array();
    for (const auto& s : r.servos) {
      servos.push_back({{"name", s.name},
                        {"torque_static_Nm", s.torque_static_Nm},
                        {"torque_rms_Nm", s.torque_rms_Nm},
                        {"torque_3sigma_Nm", s.torque_3sigma_Nm},
                        {"stall_torque_Nm", s.stall_torque_Nm},
                        {"margin", json_number(s.margin)},
                        {"gear_torque_rms_Nm", s.gear_torque_rms_Nm},
                        {"gear_torque_3sigma_Nm", s.gear_torque_3sigma_Nm},
                        {"gear_strength_Nm", s.gear_strength_Nm},
                        {"gear_margin", json_number(s.gear_margin)}});
    }
    for (const auto& j : r.joints) {
      joints.push_back({{"name", j.name}, {"force_static_N", j.force_static_N}, {"force_rms_N", json_vec(j.force_rms_N)},
                        {"force_3sigma_N", j.force_3sigma_N}});
    }
    for (const auto& m : r.miles) {
      miles.push_back({{"frequency_Hz", m.frequency_Hz}, {"q", m.q}, {"asd_g2_per_Hz", m.asd_g2_per_Hz},
                       {"effective_mass_fraction", m.effective_mass_fraction}, {"grms_miles", m.grms_miles},
                       {"grms_full_integral", m.grms_full}, {"ratio", m.ratio}});
    }
    c["response"] = {{"plate_accel_grms", json_vec(r.plate_accel_grms)}, {"servos", servos}, {"joints", joints}};
    c["miles"] = miles;
    c["spectra_csv"] = csv_name(o);
    return c;
  }

  doc::Block summary(const std::vector<const loads::Outcome*>& cases) const override {
    doc::Block b;
    b.heading(2, "Random vibration");
    b.paragraph("Response to a random base acceleration; margins at the static load plus 3 sigma.");
    doc::Table t{{"case", "input", "direction", "plate x / y / z (Grms)", "worst servo static + 3 sigma (N m)", "margin", "result"},
                 {}};
    for (const loads::Outcome* o : cases) {
      const RandomVibrationOutcome& c = as_random(*o);
      if (!c.ok()) {
        t.rows.push_back(error_row({c.name, c.input.psd.name()}, c.error, t.header.size()));
        continue;
      }
      const auto& ws = *std::min_element(c.servos.begin(), c.servos.end(), [](const auto& a, const auto& b) { return a.margin < b.margin; });
      t.row({c.name, fmt::format("{} ({:.2f} Grms)", c.input.psd.name(), c.input_grms), format_vec(c.input.direction_B),
             fmt::format("{:.2f} / {:.2f} / {:.2f}", c.plate_accel_grms.x(), c.plate_accel_grms.y(), c.plate_accel_grms.z()),
             fmt::format("{:.4f} ({})", std::abs(ws.torque_static_Nm) + ws.torque_3sigma_Nm, ws.name), margin_text(ws.margin),
             verdict_text(c.pass())});
    }
    b.table(std::move(t));
    return b;
  }

  doc::Block section(const loads::Outcome& o) const override {
    const RandomVibrationOutcome& c = as_random(o);
    doc::Block b;
    b.heading(3, c.name);
    if (!c.ok()) return b.paragraph(error_text(c.error));
    b.paragraph(c.headline + ". Spectra: " + doc::code(csv_name(o)) + ".");
    b.paragraph("Motor: the servo law's torque (against stall); gear train: the output shaft's, between crank and gears (the "
                "motor's less the rotor's inertia torque; against the gear strength). The static torque is the same for both.");
    doc::Table servos{{"servo", "static (N m)", "RMS (N m)", "3 sigma (N m)", "stall (N m)", "margin", "gear RMS (N m)",
                       "gear 3 sigma (N m)", "gear strength (N m)", "gear margin"},
                      {}};
    for (const auto& s : c.servos) {
      servos.row({s.name, fmt::format("{:.4f}", s.torque_static_Nm), fmt::format("{:.4f}", s.torque_rms_Nm),
                  fmt::format("{:.4f}", s.torque_3sigma_Nm), fmt::format("{:.4f}", s.stall_torque_Nm), margin_text(s.margin),
                  fmt::format("{:.4f}", s.gear_torque_rms_Nm), fmt::format("{:.4f}", s.gear_torque_3sigma_Nm),
                  fmt::format("{:.3f}", s.gear_strength_Nm), margin_text(s.gear_margin)});
    }
    b.table(std::move(servos));
    doc::Table joints{{"joint", "static (N)", "RMS x, y, z (N)", "3 sigma (N)", "static + 3 sigma (N)"}, {}};
    for (const auto& j : c.joints) {
      joints.row({j.name, fmt::format("{:.3f}", j.force_static_N),
                  fmt::format("{:.3f}, {:.3f}, {:.3f}", j.force_rms_N.x(), j.force_rms_N.y(), j.force_rms_N.z()),
                  fmt::format("{:.3f}", j.force_3sigma_N), fmt::format("{:.3f}", j.force_static_N + j.force_3sigma_N)});
    }
    b.table(std::move(joints));
    if (!c.miles.empty()) {
      b.paragraph("Miles' equation for each dominant mode (effective mass at least 10 % of the moving mass along the excitation):");
      doc::Table miles{{"mode (Hz)", "Q", "ASD (g^2/Hz)", "eff. mass", "Miles (Grms)", "full integral (Grms)", "ratio"}, {}};
      for (const auto& m : c.miles) {
        miles.row({fmt::format("{:.2f}", m.frequency_Hz), fmt::format("{:.2f}", m.q), fmt::format("{:.4g}", m.asd_g2_per_Hz),
                   fmt::format("{:.0f} %", 100 * m.effective_mass_fraction), fmt::format("{:.3f}", m.grms_miles),
                   fmt::format("{:.3f}", m.grms_full), fmt::format("{:.2f}", m.ratio)});
      }
      b.table(std::move(miles));
    }
    LinePlot accel = line_plot("Acceleration spectral density: input and the plate's response", "frequency (Hz)", "ASD (g^2/Hz)");
    LinePlot torque = line_plot("Servo torque spectral density", "frequency (Hz)", "(N m)^2/Hz");
    accel.log_x = accel.log_y = torque.log_x = torque.log_y = true;
    PlotSeries in;
    in.name = "input", in.dashed = true, in.x = c.f_Hz, in.y = c.input_g2_per_Hz;
    accel.series.push_back(in);
    const char* axes[3] = {"plate x", "plate y", "plate z"};
    for (int a = 0; a < 3; ++a) {
      PlotSeries s;
      s.name = axes[a], s.x = c.f_Hz, s.y = c.plate_g2_per_Hz[a];
      accel.series.push_back(s);
    }
    for (int i = 0; i < dynamics::kNumLegs; ++i) {
      PlotSeries s;
      s.name = c.servos[i].name, s.x = c.f_Hz, s.y = c.servo_Nm2_per_Hz[i];
      torque.series.push_back(s);
    }
    // Each servo's static + 3 sigma load against its allowable.
    BarChart bars{"Servo torque, static + 3 sigma", "N m", {}, {}, {"static + 3 sigma"}, {}};
    for (const auto& s : c.servos) {
      bars.rows.push_back(s.name);
      bars.values.push_back({std::abs(s.torque_static_Nm) + s.torque_3sigma_Nm});
      bars.limit.push_back(s.stall_torque_Nm / c.input.base.factor_of_safety);
    }
    b.figure(svg_line_plot(accel)).figure(svg_line_plot(torque)).figure(svg_bars(bars));
    return b;
  }

  void files(const loads::Outcome& o, ReportFiles& f) const override {
    const RandomVibrationOutcome& c = as_random(o);
    if (!c.ok()) return;
    std::string csv = "f_Hz,input_g2_per_Hz,plate_x_g2_per_Hz,plate_y_g2_per_Hz,plate_z_g2_per_Hz";
    for (int i = 1; i <= dynamics::kNumLegs; ++i) csv += fmt::format(",servo{}_Nm2_per_Hz", i);
    csv += "\n";
    for (std::size_t k = 0; k < c.f_Hz.size(); ++k) {
      csv += fmt::format("{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}", c.f_Hz[k], c.input_g2_per_Hz[k], c.plate_g2_per_Hz[0][k],
                         c.plate_g2_per_Hz[1][k], c.plate_g2_per_Hz[2][k]);
      for (int i = 0; i < dynamics::kNumLegs; ++i) csv += fmt::format(",{:.6g}", c.servo_Nm2_per_Hz[i][k]);
      csv += "\n";
    }
    f.add(csv_name(o), csv);
  }
};
}  // namespace

const CaseKind& random_vibration_kind() {
  static const RandomVibrationKind kind;
  return kind;
}

}  // namespace stewie::studies
