// type: clearance_sweep: reading the case, and its sections of every report.
#include <fmt/format.h>

#include "geometry/units.h"
#include "loads/statics/clearance_sweep.h"
#include "studies/input/case_reading.h"
#include "studies/cases/case_kind.h"
#include "studies/report/report_format.h"
#include "studies/report/svg_plot.h"

namespace stewie::studies {
namespace {
using loads::ClearanceOutcome;
using nlohmann::json;
using units::m_to_mm;
using units::rad_to_deg;

const ClearanceOutcome& as_cl(const loads::Outcome& o) { return static_cast<const ClearanceOutcome&>(o); }

class ClearanceSweepKind final : public CaseKind {
 public:
  const char* type() const override { return loads::ClearanceSweepAnalysis::kType; }

  std::vector<const MapSpec*> schema() const override {
    static const MapSpec m = case_spec(loads::ClearanceSweepAnalysis::kType, "The smallest distance between parts that should not touch, over a grid of poses.",
        {optional_key("roll_deg", "[min, max, steps]", "deg", "[0, 0, 1]", "-90 <= min <= max <= 90, 1 to 200 steps"),
         optional_key("pitch_deg", "[min, max, steps]", "deg", "[0, 0, 1]", "as roll_deg"),
         optional_key("heave_mm", "[min, max, steps]", "mm", "[0, 0, 1]", "-1000 to 1000"),
         number("min_clearance_mm", "mm", 0.0, 1000.0, 0.0, "the case fails below it")});
    return {&m};
  }

  std::unique_ptr<loads::Analysis> read(const ConfigNode& c, const std::string& name, const CaseDefaults&) const override {
    loads::ClearanceSweepCase cs;
    cs.name = name;
    cs.roll_rad = read_range(c, "roll_deg", -90.0, 90.0, units::deg_to_rad(1.0));
    cs.pitch_rad = read_range(c, "pitch_deg", -90.0, 90.0, units::deg_to_rad(1.0));
    cs.heave_m = read_range(c, "heave_mm", -1000.0, 1000.0, units::mm_to_m(1.0));
    cs.allowable_m = units::mm_to_m(c.schema_number("min_clearance_mm"));
    return std::make_unique<loads::ClearanceSweepAnalysis>(cs);
  }

  json to_json(const loads::Outcome& o) const override {
    const ClearanceOutcome& r = as_cl(o);
    const auto& in = r.input;
    auto range = [](const loads::Range& x, double scale) { return json::array({x.min * scale, x.max * scale, x.steps}); };
    json c;
    c["inputs"] = {{"roll_deg", range(in.roll_rad, rad_to_deg(1.0))},
                   {"pitch_deg", range(in.pitch_rad, rad_to_deg(1.0))},
                   {"heave_mm", range(in.heave_m, m_to_mm(1.0))},
                   {"min_clearance_mm", m_to_mm(in.allowable_m)}};
    if (!r.ok()) return c;
    c["clearance"] = {{"min_clearance_m", r.min_clearance_m},
                      {"allowable_m", in.allowable_m},
                      {"margin", json_number(r.margin)},
                      {"pair", {r.part_a, r.part_b}},
                      {"point_m", json_vec(r.point_B)},
                      {"interference", r.interference},
                      {"poses_checked", r.poses_checked},
                      {"poses_unreachable", r.poses_unreachable},
                      {"pairs_checked", r.pairs},
                      {"sample_error_bound_m", loads::ClearanceChecker::kSampleSpacing_m / 2}};
    c["pose"] = {{"servo_angles_rad", json_vec(r.worst.servo_rad)},
                 {"plate_origin_m", json_vec(r.worst.plate.p_BP_B)},
                 {"plate_rpy_rad", json_vec(r.worst_rpy_rad)},
                 {"heave_m", r.worst_heave_m}};
    return c;
  }

  doc::Block summary(const std::vector<const loads::Outcome*>& cases) const override {
    doc::Block b;
    b.heading(2, "Clearance");
    b.paragraph(fmt::format("Smallest distance between parts that should not touch, over each sweep's grid of reachable "
                            "poses (sampled to within {:.2f} mm).",
                            m_to_mm(loads::ClearanceChecker::kSampleSpacing_m / 2)));
    doc::Table t{{"case", "poses (unreachable)", "min clearance (mm)", "between", "at roll / pitch / heave", "allowable (mm)",
                  "result"},
                 {}};
    for (const loads::Outcome* o : cases) {
      const ClearanceOutcome& c = as_cl(*o);
      if (!c.ok()) {
        t.rows.push_back(error_row({c.name}, c.error, t.header.size()));
        continue;
      }
      t.row({c.name, fmt::format("{} ({})", c.poses_checked, c.poses_unreachable),
             fmt::format("{}{:.3f}", c.interference ? "INTERFERENCE " : "", m_to_mm(c.min_clearance_m)),
             c.part_a + " / " + c.part_b,
             fmt::format("{:.2f} deg / {:.2f} deg / {:.2f} mm", rad_to_deg(c.worst_rpy_rad[0]), rad_to_deg(c.worst_rpy_rad[1]),
                         m_to_mm(c.worst_heave_m)),
             fmt::format("{:.2f}", m_to_mm(c.input.allowable_m)), verdict_text(c.pass())});
    }
    b.table(std::move(t));
    return b;
  }

  doc::Block section(const loads::Outcome&) const override { return {}; }
};
}  // namespace

const CaseKind& clearance_sweep_kind() {
  static const ClearanceSweepKind kind;
  return kind;
}

}  // namespace stewie::studies
