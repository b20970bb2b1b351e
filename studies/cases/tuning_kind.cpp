// type: tuning: reading the case, and its sections of every report: the paper's tables with
// ours beside them, the closed-loop step of each gain set, the paper's |E| against the signed
// error.
#include <algorithm>
#include <fmt/format.h>

#include <cmath>

#include "geometry/units.h"
#include "loads/flight/tuning.h"
#include "studies/input/case_reading.h"
#include "studies/cases/case_kind.h"
#include "studies/report/report_format.h"
#include "studies/report/svg_plot.h"

namespace stewie::studies {
namespace {
using loads::TuningOutcome;
using nlohmann::json;
using units::rad_to_deg;

const TuningOutcome& as_tu(const loads::Outcome& o) { return static_cast<const TuningOutcome&>(o); }
double paper(double si) { return si * loads::kPaperGainPerSi; }
json finite(double v) { return json_number(v); }

json gains_json(const loads::LegGains& g) {
  return {{"kp_rad_per_m", g.kp}, {"ki_rad_per_m_s", g.ki}, {"kd_rad_s_per_m", g.kd}, {"ti_s", g.ti_s()}, {"td_s", g.td_s()},
          {"kp_paper", paper(g.kp)}, {"ki_paper", paper(g.ki)}, {"kd_paper", paper(g.kd)}};
}

json step_json(const loads::StepResponse& s) {
  return {{"label", s.label},
          {"error_mode", s.mode == control::ErrorMode::kSigned ? "signed" : "paper"},
          {"overshoot", finite(s.overshoot)},
          {"settling_s", finite(s.settling_s)},
          {"settled", s.settled},
          {"final_tilt_deg", rad_to_deg(s.final_tilt_rad)},
          {"saturated_steps", s.saturated_steps},
          {"peak_servo_torque_Nm", s.peak_servo_torque_Nm}};
}

std::string settle_text(const loads::StepResponse& s) {
  return s.settled ? fmt::format("{:.2f} s", s.settling_s) : std::string("never");
}

class TuningKind final : public CaseKind {
 public:
  const char* type() const override { return loads::TuningAnalysis::kType; }

  std::vector<const MapSpec*> schema() const override {
    static const MapSpec m = case_spec(loads::TuningAnalysis::kType, "The paper's PID tuning methods repeated on the simulated plant (docs/flight.md).",
        [] {
          std::vector<KeySpec> k = {optional_key("methods", "list of strings", "", "[ziegler_nichols, cohen_coon, custom]",
                                                 "which methods to run")};
          for (auto& p : payload_keys()) k.push_back(p);
          k.push_back(optional_key("plant", "fast | simbody", "", "fast", "which plant"));
          k.push_back(integer("seed", 0.0, 4294967295.0, 1.0, "sensor noise and biases"));
          k.push_back(number("step_deg", "deg", 0.1, 10.0, 2.0, "the closed-loop check: the base tilts by this"));
          k.push_back(number("settle_band", "", 0.01, 0.5, 0.05, "settled within this fraction of the step"));
          k.push_back(factor_of_safety_key());
          return k;
        }());
    return {&m, &payload_spec()};
  }

  std::unique_ptr<loads::Analysis> read(const ConfigNode& c, const std::string& name, const CaseDefaults& d) const override {
    loads::TuningCase t;
    t.name = name;
    if (c.has("methods")) {
      t.methods.clear();
      for (const std::string& m : c.strings("methods")) {
        if (m != "ziegler_nichols" && m != "cohen_coon" && m != "custom") c.fail("methods", "ziegler_nichols, cohen_coon or custom");
        if (std::find(t.methods.begin(), t.methods.end(), m) != t.methods.end()) {
          c.fail("methods", fmt::format("each method once ('{}' is listed twice)", m));
        }
        t.methods.push_back(m);
      }
      if (t.methods.empty()) c.fail("methods", "at least one of ziegler_nichols, cohen_coon, custom");
    }
    t.payload = read_payload(c);
    t.plant = c.choice("plant", {"fast", "simbody"}, "fast") == "fast" ? dynamics::PlantKind::kFast : dynamics::PlantKind::kSimbody;
    t.seed = static_cast<uint64_t>(c.schema_integer("seed"));
    t.step_deg = c.schema_number("step_deg");
    t.settle_band = c.schema_number("settle_band");
    t.factor_of_safety = c.schema_number("factor_of_safety", d.factor_of_safety);
    return std::make_unique<loads::TuningAnalysis>(t);
  }

  json to_json(const loads::Outcome& o) const override {
    const TuningOutcome& r = as_tu(o);
    json c;
    c["inputs"] = {{"methods", r.input.methods},
                   {"payload_kg", r.input.payload.mass_kg},
                   {"plant", dynamics::plant_name(r.input.plant)},
                   {"step_deg", r.input.step_deg},
                   {"settle_band", r.input.settle_band},
                   {"paper_units", "deg of servo per mm of ball height (1 deg/mm = 17.45 rad/m)"}};
    if (!r.ok()) return c;
    json methods = json::array();
    for (const auto& m : r.methods) {
      json legs = json::array();
      for (std::size_t i = 0; i < m.legs.size(); ++i) {
        const loads::LegIdentification& l = m.legs[i];
        json leg = {{"name", l.leg}, {"ok", l.ok}, {"gains", gains_json(l.gains)}};
        if (!l.ok) leg["why"] = l.why;
        if (m.method == "ziegler_nichols") {
          const loads::PaperTuningRow& p = loads::paper_ziegler_nichols()[i];
          leg["ku_rad_per_m"] = l.ku;
          leg["ku_paper"] = paper(l.ku);
          leg["tu_s"] = l.tu_s;
          leg["paper"] = {{"ku", p.ku}, {"tu_s", p.tu}, {"kp", p.kp}, {"ti_s", p.ti}, {"td_s", p.td}};
        } else if (m.method == "cohen_coon") {
          const loads::PaperCohenCoonRow& p = loads::paper_cohen_coon()[i];
          leg["k_m_per_rad"] = l.k;
          leg["k_mm_per_deg"] = l.k * 1e3 * units::kPi / 180.0;
          leg["tau_d_s"] = l.tau_d_s;
          leg["tau_m_s"] = l.tau_m_s;
          leg["t1_s"] = l.t1_s;
          leg["t2_s"] = l.t2_s;
          leg["paper"] = {{"k", p.k}, {"tau_d_s", p.tau_d}, {"tau_m_s", p.tau_m}, {"kp", p.kp}, {"ti_s", p.ti}, {"td_s", p.td}};
        }
        legs.push_back(leg);
      }
      methods.push_back({{"method", m.method}, {"legs", legs}, {"step", step_json(m.step)}});
    }
    c["methods"] = methods;
    c["error_modes"] = {{"signed", step_json(r.signed_error)}, {"paper", step_json(r.paper_error)}};
    return c;
  }

  doc::Block summary(const std::vector<const loads::Outcome*>& cases) const override {
    doc::Block b;
    b.heading(2, "Tuning");
    b.paragraph("The paper's tuning methods repeated on the simulated plant with the firmware in the loop. Each gain set flies a "
                "closed-loop step: the base tilts and the plate must level again.");
    doc::Table t{{"case", "method", "overshoot", "settles in", "final tilt (deg)", "result"}, {}};
    for (const loads::Outcome* o : cases) {
      const TuningOutcome& c = as_tu(*o);
      if (!c.ok()) {
        t.rows.push_back(error_row({c.name}, c.error, t.header.size()));
        continue;
      }
      for (const auto& m : c.methods) {
        t.row({c.name, m.method, fmt::format("{:.0f} %", 100 * m.step.overshoot), settle_text(m.step),
               fmt::format("{:.2f}", rad_to_deg(m.step.final_tilt_rad)),
               m.step.settled ? doc::pass("settles") : doc::fail("does not settle")});
      }
    }
    b.table(std::move(t));
    return b;
  }

  doc::Block section(const loads::Outcome& o) const override {
    const TuningOutcome& c = as_tu(o);
    doc::Block b;
    b.heading(3, c.name);
    if (!c.ok()) return b.paragraph(error_text(c.error));
    b.paragraph(c.headline + ".");
    b.paragraph("Gains in the paper's units, read as deg/mm (servo degrees per millimetre of ball height); SI in report.json.");
    for (const auto& m : c.methods) {
      if (m.method == "ziegler_nichols") {
        b.paragraph("Ziegler-Nichols (closed loop, proportional only, one leg at a time to a fixed set-point):");
        doc::Table t{{"leg", "Ku", "tau_u (s)", "Kp", "Ti (s)", "Td (s)", "paper Ku", "paper tau_u", "paper Kp", "paper Ti", "paper Td"},
                     {}};
        for (std::size_t i = 0; i < m.legs.size(); ++i) {
          const auto& l = m.legs[i];
          const auto& p = loads::paper_ziegler_nichols()[i];
          std::vector<doc::Cell> row = {l.leg};
          if (!l.ok) {
            row.emplace_back(doc::Text(l.why), 5);
          } else {
            row.insert(row.end(), {fmt::format("{:.2f}", paper(l.ku)), fmt::format("{:.3f}", l.tu_s), fmt::format("{:.2f}", paper(l.gains.kp)),
                                   fmt::format("{:.3f}", l.gains.ti_s()), fmt::format("{:.4f}", l.gains.td_s())});
          }
          row.insert(row.end(), {fmt::format("{}", p.ku), fmt::format("{}", p.tu), fmt::format("{}", p.kp), fmt::format("{}", p.ti),
                                 fmt::format("{}", p.td)});
          t.row(std::move(row));
        }
        b.table(std::move(t));
      } else if (m.method == "cohen_coon") {
        b.paragraph("Cohen-Coon (open-loop servo step, first order plus dead time through the paper's two points):");
        doc::Table t{{"leg", "K (mm/deg)", "tau_d (s)", "tau_m (s)", "Kp", "Ti (s)", "Td (s)", "paper K", "paper tau_d", "paper tau_m",
                      "paper Kp", "paper Ti", "paper Td"},
                     {}};
        for (std::size_t i = 0; i < m.legs.size(); ++i) {
          const auto& l = m.legs[i];
          const auto& p = loads::paper_cohen_coon()[i];
          std::vector<doc::Cell> row = {l.leg};
          if (!l.ok) {
            row.emplace_back(doc::Text(l.why), 6);
          } else {
            // K in m/rad, shown in mm per degree.
            row.insert(row.end(), {fmt::format("{:.3f}", units::deg_to_rad(units::m_to_mm(l.k))), fmt::format("{:.4f}", l.tau_d_s),
                                   fmt::format("{:.4f}", l.tau_m_s), fmt::format("{:.2f}", paper(l.gains.kp)),
                                   fmt::format("{:.4f}", l.gains.ti_s()), fmt::format("{:.4f}", l.gains.td_s())});
          }
          row.insert(row.end(), {fmt::format("{}", p.k), fmt::format("{}", p.tau_d), fmt::format("{}", p.tau_m), fmt::format("{}", p.kp),
                                 fmt::format("{}", p.ti), fmt::format("{}", p.td)});
          t.row(std::move(row));
        }
        b.table(std::move(t));
      }
    }
    doc::Table steps{{"step response", "overshoot", "settles in", "final tilt (deg)", "saturated steps", "peak servo (N m)"}, {}};
    auto row = [&](const loads::StepResponse& s) {
      steps.row({s.label, fmt::format("{:.0f} %", 100 * s.overshoot), settle_text(s), fmt::format("{:.2f}", rad_to_deg(s.final_tilt_rad)),
                 std::to_string(s.saturated_steps), fmt::format("{:.3f}", s.peak_servo_torque_Nm)});
    };
    for (const auto& m : c.methods) row(m.step);
    row(c.signed_error);
    row(c.paper_error);
    b.table(std::move(steps));
    LinePlot methods = line_plot("Closed-loop step: plate tilt about the step's axis", "time (s)", "tilt (deg)");
    LinePlot modes = line_plot("Error modes with the firmware's gains: signed E and the paper's abs(E)", "time (s)", "tilt (deg)");
    auto series = [](const loads::StepResponse& s) {
      PlotSeries p;
      p.name = s.label;
      for (std::size_t k = 0; k < s.t_s.size(); ++k) p.x.push_back(s.t_s[k]), p.y.push_back(rad_to_deg(s.tilt_rad[k]));
      return p;
    };
    for (const auto& m : c.methods) methods.series.push_back(series(m.step));
    methods.series.push_back(series(c.signed_error));
    modes.series = {series(c.signed_error), series(c.paper_error)};
    methods.x_markers = modes.x_markers = {{3.0, "base tilts"}};
    b.figure(svg_line_plot(methods)).figure(svg_line_plot(modes));
    return b;
  }
};
}  // namespace

const CaseKind& tuning_kind() {
  static const TuningKind kind;
  return kind;
}

}  // namespace stewie::studies
