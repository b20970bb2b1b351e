// type: envelope: reading the case (the pose grid, the load factors as magnitudes times
// directions, the payloads), and its sections of every report: the worst of each quantity with
// the case that produced it, heat maps of the worst servo margin over roll and pitch, and the
// results stream (<case>.csv.gz).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "geometry/units.h"
#include "loads/statics/envelope.h"
#include "studies/input/case_reading.h"
#include "studies/cases/case_kind.h"
#include "studies/report/report_format.h"
#include "studies/report/svg_plot.h"

namespace stewie::studies {
namespace {
using loads::EnvelopeOutcome;
using loads::EnvelopePoint;
using nlohmann::json;
using units::m_to_mm;
using units::rad_to_deg;

constexpr int kMaxDirections = 10000;
constexpr int kMaxPayloads = 100;
// Heat maps stay bounded: at most this many heave levels, and cells per side.
constexpr int kMaxHeatMaps = 16;
constexpr int kMaxCellsPerSide = 50;

const EnvelopeOutcome& as_env(const loads::Outcome& o) { return static_cast<const EnvelopeOutcome&>(o); }

json range_json(const loads::Range& r, double scale) { return json::array({r.min * scale, r.max * scale, r.steps}); }

json case_json(const EnvelopePoint& p) {
  return {{"index", p.index},
          {"pose", {{"roll_deg", rad_to_deg(p.roll_rad)}, {"pitch_deg", rad_to_deg(p.pitch_rad)}, {"heave_mm", m_to_mm(p.heave_m)}}},
          {"load_factor_g", json_vec(p.load_factor_g)},
          {"payload_kg", p.payload_kg}};
}

std::string case_text(const EnvelopePoint& p) {
  return fmt::format("roll {:.2f} deg, pitch {:.2f} deg, heave {:.2f} mm, load {} g, payload {:g} kg", rad_to_deg(p.roll_rad),
                     rad_to_deg(p.pitch_rad), m_to_mm(p.heave_m), format_vec(p.load_factor_g, "{:.3g}"), p.payload_kg);
}

// A mass list under `key`: `0.612` or `[0, 0.612]`.
std::vector<double> read_masses(const ConfigNode& c, const std::string& key, const std::string& what) {
  const std::string expected = fmt::format("{} from 0 to 100 kg, or a list of 1 to {} of them", what, kMaxPayloads);
  if (c.is_scalar(key)) return {c.number_in(key, 0.0, 100.0)};
  std::vector<double> out;
  for (const std::string& s : c.strings(key)) {
    char* end = nullptr;
    const double m = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != '\0' || !(m >= 0.0 && m <= 100.0)) c.fail(key, expected);
    out.push_back(m);
  }
  if (out.empty() || out.size() > kMaxPayloads) c.fail(key, expected);
  return out;
}

const MapSpec& envelope_payload_spec() {
  static const MapSpec m{
      "payload",
      "A payload body on the plate (instead of payload_kg, point masses at the plate point): every mass of the list "
      "with the same centre of mass, its inertia scaled with the mass.",
      {required_key("mass_kg", "number | list of numbers", "kg", "0 to 100 kg, 1 to 100 of them; every case runs with each"),
       optional_key("com_mm", "[x, y, z]", "mm", "[0, 0, 0]", "centre of mass from the plate point, plate frame"),
       optional_key("inertia_kgm2", "[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]", "kg m^2", "a point mass",
                    "about the centre of mass, at the list's largest mass (the others scale it)")}};
  return m;
}

// The payloads: `payload_kg: 0.612` or `payload_kg: [0, 0.612]` (points at the plate point),
// or `payload: {mass_kg: [...], com_mm, inertia_kgm2}` (one body at several masses).
void read_payloads(const ConfigNode& c, loads::EnvelopeCase& e) {
  if (c.has("payload_kg") && c.has("payload")) c.fail_message("payload", "give either payload_kg or payload, not both");
  if (!c.has("payload")) {
    c.optional_map("payload");
    e.payload_body = dynamics::Payload::point(0.0);
    if (!c.has("payload_kg")) {
      c.number("payload_kg", 0.0);
      e.payloads_kg = {0.0};
      return;
    }
    e.payloads_kg = read_masses(c, "payload_kg", "a point payload");
    return;
  }
  if (!c.has("payload_kg")) c.number("payload_kg", 0.0);
  const ConfigNode p = c.map("payload");
  p.expect(envelope_payload_spec());
  e.payload_body = read_payload_shape(p);
  e.payloads_kg = read_masses(p, "mass_kg", "a payload mass");
  e.payload_body.mass_kg = *std::max_element(e.payloads_kg.begin(), e.payloads_kg.end());
  p.finish();
}

// ---- Heat maps --------------------------------------------------------------------------

// Colours of a set of maps (a case's every-load maps share one, so its heave levels compare): red for negative margins,
// from light at the least negative to dark at the worst; green for positive ones, from pale to
// full at the best. Spreading each sign over its own range shows the shape of a map even when
// every pose fails (or passes) by a similar margin.
struct MarginScale {
  double neg_lo = 0.0, neg_hi = 0.0;  // the most and the least negative margin
  double pos_lo = 0.0, pos_hi = 0.0;  // the smallest and the largest non-negative finite margin
  bool any_neg = false, any_pos = false;
  void add(double m) {
    if (!std::isfinite(m)) return;
    if (m < 0.0) {
      neg_lo = any_neg ? std::min(neg_lo, m) : m, neg_hi = any_neg ? std::max(neg_hi, m) : m, any_neg = true;
    } else {
      pos_lo = any_pos ? std::min(pos_lo, m) : m, pos_hi = any_pos ? std::max(pos_hi, m) : m, any_pos = true;
    }
  }
  std::string colour(double m) const {
    if (std::isnan(m)) return "#d0d0d0";   // skipped
    if (!std::isfinite(m)) return "#ffffff";  // nothing applied
    auto mix = [](double t, int r0, int g0, int b0, int r1, int g1, int b1) {
      t = std::clamp(t, 0.0, 1.0);
      return fmt::format("#{:02x}{:02x}{:02x}", static_cast<int>(r0 + (r1 - r0) * t), static_cast<int>(g0 + (g1 - g0) * t),
                         static_cast<int>(b0 + (b1 - b0) * t));
    };
    if (m < 0.0) return mix(neg_hi > neg_lo ? (neg_hi - m) / (neg_hi - neg_lo) : 1.0, 245, 183, 177, 150, 0, 0);
    return mix(pos_hi > pos_lo ? (m - pos_lo) / (pos_hi - pos_lo) : 1.0, 226, 242, 218, 30, 130, 50);
  }
  std::vector<std::pair<double, std::string>> legend() const {
    std::vector<std::pair<double, std::string>> out;
    if (any_pos) {
      out.push_back({pos_hi, format_margin(pos_hi)});
      if (pos_hi > pos_lo) out.push_back({pos_lo, format_margin(pos_lo)});
    }
    if (any_neg) {
      if (neg_hi > neg_lo) out.push_back({neg_hi, format_margin(neg_hi)});
      out.push_back({neg_lo, format_margin(neg_lo)});
    }
    out.push_back({std::numeric_limits<double>::quiet_NaN(), "skipped"});
    return out;
  }
};

MarginScale scale_of(const std::vector<double>& margins) {
  MarginScale s;
  for (double m : margins) s.add(m);
  return s;
}

// One roll x pitch map at heave index ih of `margins` (grid order), each cell the worst
// (smallest) margin of the grid points it covers.
std::string heat_map(const EnvelopeOutcome& o, const MarginScale& scale, const std::vector<double>& margins, int ih,
                     const std::string& title) {
  const auto& in = o.input;
  const int nr = in.roll_rad.steps, np = in.pitch_rad.steps, nh = in.heave_m.steps;
  const int bx = std::min(nr, kMaxCellsPerSide), by = std::min(np, kMaxCellsPerSide);
  std::vector<double> cell(static_cast<std::size_t>(bx) * by, std::numeric_limits<double>::quiet_NaN());
  for (int ir = 0; ir < nr; ++ir) {
    for (int ip = 0; ip < np; ++ip) {
      const double m = margins[(static_cast<std::size_t>(ir) * np + ip) * nh + ih];
      double& c = cell[static_cast<std::size_t>(ir * bx / nr) * by + ip * by / np];
      if (!std::isnan(m) && (std::isnan(c) || m < c)) c = m;
    }
  }
  const int size = 14, left = 58, top = 30, legend = 120;
  const int w = left + bx * size + legend, h = top + by * size + 40;
  std::string s = fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-size=\"11\">", w, h);
  s += fmt::format("<text x=\"{}\" y=\"16\" font-weight=\"bold\">{}</text>", left, escape_html(title));
  for (int x = 0; x < bx; ++x) {
    for (int y = 0; y < by; ++y) {
      const double m = cell[static_cast<std::size_t>(x) * by + y];
      // Pitch grows upward.
      s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" stroke=\"#fff\" stroke-width=\"0.5\">"
                       "<title>roll {:.2f} deg, pitch {:.2f} deg: {}</title></rect>",
                       left + x * size, top + (by - 1 - y) * size, size, size, scale.colour(m),
                       rad_to_deg(in.roll_rad.at(x * nr / bx)), rad_to_deg(in.pitch_rad.at(y * np / by)),
                       std::isnan(m) ? std::string("skipped") : "margin " + format_margin(m));
    }
  }
  const int x1 = left + bx * size, y1 = top + by * size;
  s += fmt::format("<text x=\"{}\" y=\"{}\">{:.3g}</text><text x=\"{}\" y=\"{}\" text-anchor=\"end\">{:.3g}</text>", left,
                   y1 + 13, rad_to_deg(in.roll_rad.min), x1, y1 + 13, rad_to_deg(in.roll_rad.max));
  s += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">roll (deg)</text>", (left + x1) / 2, y1 + 28);
  s += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{:.3g}</text><text x=\"{}\" y=\"{}\" text-anchor=\"end\">{:.3g}</text>",
                   left - 4, y1, rad_to_deg(in.pitch_rad.min), left - 4, top + 10, rad_to_deg(in.pitch_rad.max));
  s += fmt::format("<text x=\"12\" y=\"{}\" transform=\"rotate(-90 12 {})\" text-anchor=\"middle\">pitch (deg)</text>",
                   (top + y1) / 2, (top + y1) / 2);
  int ly = top;
  for (const auto& [m, label] : scale.legend()) {
    s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"12\" height=\"12\" fill=\"{}\" stroke=\"#999\" stroke-width=\"0.5\"/>"
                     "<text x=\"{}\" y=\"{}\">{}</text>",
                     x1 + 12, ly, scale.colour(m), x1 + 28, ly + 10, label);
    ly += 16;
  }
  return s + "</svg>";
}

// The heave levels to draw: all of them up to kMaxHeatMaps, else evenly spread ones and the
// worst case's.
std::vector<int> heave_levels(const EnvelopeOutcome& o) {
  const int nh = o.input.heave_m.steps;
  const int worst = o.worst_servo.at.pose % nh;
  std::vector<int> out;
  if (nh <= kMaxHeatMaps) {
    for (int i = 0; i < nh; ++i) out.push_back(i);
    return out;
  }
  for (int k = 0; k < kMaxHeatMaps - 1; ++k) out.push_back(k * (nh - 1) / (kMaxHeatMaps - 2));
  out.push_back(worst);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// The envelope's `load_factor_g` mapping: magnitudes along directions.
const MapSpec& load_factor_spec() {
  static const MapSpec m{
      "load_factor_g",
      "The cases' apparent gravity in the base frame: every magnitude along every direction (pad: 1 g along [0, 0, -1]).",
      {required_key("magnitude", "[min, max, steps]", "g", "0 <= min <= max <= 100, 1 to 200 steps"),
       required_key("directions", "number | list of [x, y, z]", "",
                    fmt::format("a count (1 to {}) spread evenly over the sphere (a Fibonacci sphere), or a list of "
                                "directions (not zero; normalised)",
                                kMaxDirections))}};
  return m;
}

class EnvelopeKind final : public CaseKind {
 public:
  const char* type() const override { return loads::EnvelopeAnalysis::kType; }

  std::vector<const MapSpec*> schema() const override {
    static const MapSpec m = case_spec(loads::EnvelopeAnalysis::kType,
        "The worst servo torque, joint force and link stress over a grid of poses, load directions and magnitudes, and "
        "payloads, with the case that produced each (docs/envelope.md).",
        [] {
          std::vector<KeySpec> k = {
              optional_key("roll_deg", "[min, max, steps]", "deg", "[0, 0, 1]",
                           "-90 <= min <= max <= 90, 1 to 200 steps; poses beyond the servo travel are skipped"),
              optional_key("pitch_deg", "[min, max, steps]", "deg", "[0, 0, 1]", "as roll_deg"),
              optional_key("heave_mm", "[min, max, steps]", "mm", "[0, 0, 1]", "-1000 to 1000, 1 to 200 steps; from home"),
              required_key("load_factor_g", "mapping", "", "the apparent gravity of the cases: see `load_factor_g`"),
              optional_key("payload_kg", "number | list of numbers", "kg", "0",
                           "point payloads at the plate point (0 to 100 kg, 1 to 100 of them); every case runs with each"),
              optional_key("payload", "mapping", "", "", "a payload body at several masses instead: see `payload`"),
              factor_of_safety_key(),
              number_computed("yield_factor", "", 1.0, 10.0, "the study's", "factor on yield for the link stresses"),
              optional_key("link_stress", "true | false", "", "true",
                           "find the worst link stress too (when the robot file gives the links' sections)"),
              number("self_check_samples", "", 0.0, 1000.0, 20.0, "cases re-solved with Simbody to check the kernel"),
              integer("seed", 0.0, 4294967295.0, 1.0, "which cases the self-check samples"),
              optional_key("results_csv", "true | false", "", "false", "stream every case to cases/<case>/results.csv.gz in the report (41 bytes a case: the run prints the rows and the size first)")};
          return k;
        }());
    return {&m, &load_factor_spec(), &envelope_payload_spec()};
  }

  std::unique_ptr<loads::Analysis> read(const ConfigNode& c, const std::string& name, const CaseDefaults& d) const override {
    loads::EnvelopeCase e;
    e.name = name;
    e.roll_rad = read_range(c, "roll_deg", -90.0, 90.0, units::deg_to_rad(1.0));
    e.pitch_rad = read_range(c, "pitch_deg", -90.0, 90.0, units::deg_to_rad(1.0));
    e.heave_m = read_range(c, "heave_mm", -1000.0, 1000.0, units::mm_to_m(1.0));

    const ConfigNode lf = c.map("load_factor_g");
    lf.expect(load_factor_spec());
    e.magnitude_g = read_range(lf, "magnitude", 0.0, 100.0, 1.0);
    if (lf.is_scalar("directions")) {
      const double n = lf.number_in("directions", 1.0, kMaxDirections);
      if (n != std::floor(n)) lf.fail("directions", fmt::format("a whole number of directions from 1 to {}", kMaxDirections));
      e.directions = loads::fibonacci_sphere(static_cast<int>(n));
      e.directions_description = fmt::format("{} (Fibonacci sphere)", static_cast<int>(n));
    } else {
      const auto rows = lf.rows("directions", 3);
      if (rows.size() > kMaxDirections) lf.fail("directions", fmt::format("at most {} directions", kMaxDirections));
      for (const auto& r : rows) {
        const Eigen::Vector3d v(r[0], r[1], r[2]);
        if (!(v.norm() > 1e-9)) lf.fail("directions", "directions [x, y, z] that are not zero");
        e.directions.push_back(v.normalized());
      }
      e.directions_description = fmt::format("a list of {}", e.directions.size());
    }
    lf.finish();

    read_payloads(c, e);
    e.factor_of_safety = c.schema_number("factor_of_safety", d.factor_of_safety);
    e.strength.yield = c.schema_number("yield_factor", d.yield_factor);
    e.strength.ultimate = d.ultimate_factor;  // not used by the envelope's link check (yield only)
    e.link_stress = c.boolean("link_stress", true);
    const double samples = c.schema_number("self_check_samples");
    if (samples != std::floor(samples)) c.fail("self_check_samples", "a whole number from 0 to 1000");
    e.self_check_samples = static_cast<int>(samples);
    e.seed = static_cast<std::uint64_t>(c.schema_integer("seed"));
    e.write_csv = c.boolean("results_csv", false);
    return std::make_unique<loads::EnvelopeAnalysis>(e);
  }

  json to_json(const loads::Outcome& o) const override {
    const EnvelopeOutcome& r = as_env(o);
    const auto& in = r.input;
    json c;
    c["inputs"] = {{"roll_deg", range_json(in.roll_rad, rad_to_deg(1.0))},
                   {"pitch_deg", range_json(in.pitch_rad, rad_to_deg(1.0))},
                   {"heave_mm", range_json(in.heave_m, m_to_mm(1.0))},
                   {"load_factor_g", {{"magnitude", range_json(in.magnitude_g, 1.0)}, {"directions", in.directions_description}}},
                   {"payload_kg", in.payloads_kg},
                   {"payload", {{"mass_kg", in.payloads_kg},
                                {"com_m", json_vec(in.payload_body.p_PQ_P)},
                                {"inertia_at_kg", in.payload_body.mass_kg},
                                {"inertia_kgm2", {in.payload_body.I_Q_P(0, 0), in.payload_body.I_Q_P(1, 1), in.payload_body.I_Q_P(2, 2),
                                                  in.payload_body.I_Q_P(0, 1), in.payload_body.I_Q_P(0, 2), in.payload_body.I_Q_P(1, 2)}}}},
                   {"factor_of_safety", in.factor_of_safety},
                   {"yield_factor", in.strength.yield}};
    if (!r.ok()) return c;
    c["cases_total"] = r.cases_total;
    c["cases_evaluated"] = r.cases_evaluated;
    c["poses_evaluated"] = r.poses_evaluated;
    c["poses_skipped"] = r.poses_skipped;
    c["skipped"] = {{"beyond_travel", r.skipped_beyond_travel}, {"unreachable", r.skipped_unreachable},
                    {"singular", r.skipped_singular}};
    json worst;
    worst["servo_torque"] = {{"value_Nm", r.worst_servo.torque_Nm},
                             {"margin", json_number(r.worst_servo.margin)},
                             {"allowable_torque_Nm", r.allowable_torque_Nm},
                             {"name", r.worst_servo.name},
                             {"case", case_json(r.worst_servo.at)}};
    worst["joint_force"] = {{"value_N", r.worst_joint.force_N}, {"name", r.worst_joint.name}, {"case", case_json(r.worst_joint.at)}};
    if (r.link) {
      worst["link_stress"] = {{"value_Pa", r.link->von_mises_Pa},
                              {"margin_yield", json_number(r.link->margin_yield)},
                              {"name", r.link->name},
                              {"case", case_json(r.link->at)},
                              {"exact", true},
                              {"evaluations", r.link->evaluations},
                              {"candidates", r.link->candidates}};
    } else {
      worst["link_stress"] = nullptr;
    }
    c["worst"] = worst;
    json servos = json::array(), joints = json::array();
    for (const auto& s : r.servos) {
      servos.push_back({{"name", s.name},
                        {"value_Nm", s.torque_Nm},
                        {"margin", json_number(s.margin)},
                        {"gear_torque_Nm", s.gear_torque_Nm},
                        {"gear_margin", json_number(s.gear_margin)},
                        {"case", case_json(s.at)}});
    }
    for (const auto& j : r.joints) joints.push_back({{"name", j.name}, {"value_N", j.force_N}, {"case", case_json(j.at)}});
    c["servos"] = servos;
    c["joints"] = joints;
    c["self_check"] = {{"against", "simbody"},
                       {"sampled", r.self_check.sampled},
                       {"worst_relative_difference", json_number(r.self_check.worst_relative_difference)},
                       {"link_stress_relative_difference", r.self_check.link_stress_relative_difference},
                       {"link_bound_violations", r.self_check.link_bound_violations},
                       {"seconds", r.self_check_seconds}};
    if (!r.self_check.error.empty()) c["self_check"]["error"] = r.self_check.error;
    c["timing"] = {{"seconds", r.seconds}, {"cases_per_s", r.cases_per_s()}, {"threads", r.threads}};
    c["results_csv"] = r.results_csv.empty() ? json(nullptr) : json(case_file(r.name, r.results_csv));
    return c;
  }

  doc::Block summary(const std::vector<const loads::Outcome*>& cases) const override {
    doc::Block b;
    b.heading(2, "Envelopes");
    b.paragraph("The worst of each quantity over every pose, load direction, magnitude and payload of the grid "
                "(docs/envelope.md); poses beyond the servo travel, unreachable or singular are skipped.");
    doc::Table t{{"case", "cases (poses skipped)", "worst servo (N m)", "margin", "worst joint (N)", "link margin", "self-check",
                  "cases/s", "result"},
                 {}};
    for (const loads::Outcome* o : cases) {
      const EnvelopeOutcome& c = as_env(*o);
      if (!c.ok()) {
        t.rows.push_back(error_row({c.name}, c.error, t.header.size()));
        continue;
      }
      t.row({c.name, fmt::format("{} ({})", c.cases_evaluated, c.poses_skipped),
             fmt::format("{:.4f} ({})", c.worst_servo.torque_Nm, c.worst_servo.name), margin_text(c.worst_servo.margin),
             fmt::format("{:.2f} ({})", c.worst_joint.force_N, c.worst_joint.name),
             c.link ? margin_text(c.link->margin_yield) + " (" + c.link->name + ")" : doc::Text("n/a"),
             fmt::format("{:.1e}", c.self_check.worst_relative_difference), fmt::format("{:.3g}", c.cases_per_s()),
             verdict_text(c.pass())});
    }
    b.table(std::move(t));
    return b;
  }

  doc::Block section(const loads::Outcome& o) const override {
    const EnvelopeOutcome& c = as_env(o);
    doc::Block b;
    b.heading(3, c.name);
    if (!c.ok()) return b.paragraph(error_text(c.error));
    b.paragraph(c.headline + ".");
    doc::Text grid = fmt::format("{} poses x {} payloads x {} directions x {} magnitudes: {} cases evaluated, {} poses skipped ({} "
                                 "beyond the servo travel, {} unreachable, {} singular), in {:.2f} s on {} threads ({:.3g} cases/s).",
                                 c.poses_total, c.input.payloads_kg.size(), c.input.directions.size(), c.input.magnitude_g.steps,
                                 c.cases_evaluated, c.poses_skipped, c.skipped_beyond_travel, c.skipped_unreachable,
                                 c.skipped_singular, c.seconds, c.threads, c.cases_per_s());
    if (!c.results_csv.empty()) grid += " Every case: " + doc::code(case_file(c.name, c.results_csv)) + ".";
    b.paragraph(grid);
    if (!c.input.payload_body.p_PQ_P.isZero()) {
      const Eigen::Vector3d& com = c.input.payload_body.p_PQ_P;
      b.paragraph(fmt::format("Payload body: centre of mass {} mm from the plate point (plate frame).",
                              format_vec({m_to_mm(com.x()), m_to_mm(com.y()), m_to_mm(com.z())}, "{:.3g}")));
    }
    doc::Table worst{{"worst", "value", "margin", "case"}, {}};
    for (const auto& s : c.servos) {
      worst.row({"servo " + s.name, fmt::format("{:.4f} N m", s.torque_Nm), margin_text(s.margin), case_text(s.at)});
      worst.row({"gear train " + s.name, fmt::format("{:.4f} N m", s.gear_torque_Nm), margin_text(s.gear_margin), "the same"});
    }
    for (const auto& j : c.joints) worst.row({"joint " + j.name, fmt::format("{:.2f} N", j.force_N), "", case_text(j.at)});
    if (c.link) {
      worst.row({"link stress " + c.link->name, fmt::format("{:.3g} MPa", units::Pa_to_MPa(c.link->von_mises_Pa)),
                 margin_text(c.link->margin_yield) + " (yield)", case_text(c.link->at)});
    }
    b.table(std::move(worst));
    b.paragraph(fmt::format("Self-check against Simbody: {} cases, worst relative difference {:.1e} (link stress {:.1e}, {} bound "
                            "violations).",
                            c.self_check.sampled, c.self_check.worst_relative_difference,
                            c.self_check.link_stress_relative_difference, c.self_check.link_bound_violations));
    // Heat maps of the worst servo margin: one per heave level over every direction, magnitude
    // and payload, and one of the worst case's direction alone at its heave level.
    const int nh = c.input.heave_m.steps;
    const MarginScale scale = scale_of(c.pose_margin);
    std::vector<std::string> maps;
    for (int ih : heave_levels(c)) {
      maps.push_back(heat_map(c, scale, c.pose_margin, ih, fmt::format("heave {:.2f} mm: every load", m_to_mm(c.input.heave_m.at(ih)))));
    }
    const int worst_ih = c.worst_servo.at.pose % nh;
    maps.push_back(heat_map(c, scale_of(c.pose_margin_worst_direction), c.pose_margin_worst_direction, worst_ih,
                            fmt::format("heave {:.2f} mm: the worst direction {}", m_to_mm(c.input.heave_m.at(worst_ih)),
                                        format_vec(c.input.directions[c.worst_servo.at.direction], "{:.3f}"))));
    b.figure(std::move(maps),
             "Worst servo margin over roll and pitch (red: negative, darker is worse; green: positive; grey: poses skipped).");
    return b;
  }

  void files(const loads::Outcome& o, ReportFiles& f) const override {
    // The rows were streamed to a file during the run: copied into the report by the kernel
    // as it is written, never read into memory (docs/envelope.md).
    const EnvelopeOutcome& c = as_env(o);
    if (!c.ok() || c.results_csv.empty()) return;
    f.add_copy(case_file(c.name, c.results_csv), c.results_path);
  }
};
}  // namespace

const CaseKind& envelope_kind() {
  static const EnvelopeKind kind;
  return kind;
}

}  // namespace stewie::studies
