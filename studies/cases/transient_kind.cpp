// type: transient: reading the case, and its sections of every report.
#include <filesystem>
#include <fmt/format.h>

#include <limits>

#include "geometry/units.h"
#include "loads/transient/transient.h"
#include "studies/input/base_motion_csv.h"
#include "studies/input/case_reading.h"
#include "studies/cases/case_kind.h"
#include "studies/report/report_format.h"
#include "studies/report/svg_plot.h"

namespace stewie::studies {
namespace {
using loads::TransientOutcome;
using nlohmann::json;
using units::rad_to_deg;

// Output rows beyond this are a units mistake (a week at 1 kHz), and would not fit a report.
constexpr double kMaxSamples = 5e6;

const TransientOutcome& as_tr(const loads::Outcome& o) { return static_cast<const TransientOutcome&>(o); }

std::string csv_name(const loads::Outcome& o) { return case_file(o.name, "samples.csv"); }

json pose_json(const loads::PoseSpec& p) {
  if (p.kind == loads::PoseSpec::Kind::kServoAngles) return {{"servo_angles_rad", json_vec(p.servo_rad)}};
  return {{"roll_rad", p.roll_rad}, {"pitch_rad", p.pitch_rad}, {"heave_m", p.heave_m}};
}

// The transient's `servo_step` mapping.
const MapSpec& servo_step_spec() {
  static const MapSpec m{"servo_step",
                            "A step of the commanded pose.",
                            {required_number("at_s", "s", 0.0, std::numeric_limits<double>::quiet_NaN(), "when (up to duration_s)"),
                             pose_key("the new commanded pose")}};
  return m;
}

class TransientKind final : public CaseKind {
 public:
  const char* type() const override { return loads::TransientAnalysis::kType; }

  std::vector<const MapSpec*> schema() const override {
    static const MapSpec m = case_spec(loads::TransientAnalysis::kType, "The plant in time: a constant load or a base motion, with an optional servo step.",
        [] {
          std::vector<KeySpec> k = {required_number("duration_s", "s", 1e-3, 3600.0, "simulated time"),
                                    optional_key("load_factor_g", "[x, y, z]", "g", "", "a constant load (or base_motion)"),
                                    optional_key("base_motion", "string", "", "",
                                                 "a CSV of t_s, ax, ay, az, wx, wy, wz (base frame, SI), relative to the study")};
          for (auto& p : payload_keys()) k.push_back(p);
          k.push_back(pose_key("the commanded and initial pose, at rest"));
          k.push_back(optional_key("servo_step", "mapping", "", "", "a new commanded pose at a time: see `servo_step`"));
          k.push_back(optional_key("plant", "simbody | fast", "", "simbody", "which plant integrates it (docs/dynamics.md)"));
          k.push_back(number("output_hz", "Hz", 1.0, 1e5, 1000.0, "rows of the samples CSV per second"));
          k.push_back(factor_of_safety_key());
          return k;
        }());
    return {&m, &servo_step_spec(), &pose_spec(), &payload_spec()};
  }

  std::unique_ptr<loads::Analysis> read(const ConfigNode& c, const std::string& name, const CaseDefaults& d) const override {
    loads::TransientCase t;
    t.name = name;
    t.duration_s = c.schema_number("duration_s");
    if (c.has("load_factor_g") == c.has("base_motion")) {
      c.fail_message("", "give one of load_factor_g (a constant load) or base_motion (a CSV of t_s, ax, ay, az, wx, wy, wz)");
    }
    if (c.has("load_factor_g")) {
      const Eigen::Vector3d g = read_load_factor(c);
      t.load_factor_g = g / units::kStandardGravity_mps2;
      t.base = std::make_shared<const dynamics::BaseMotion>(dynamics::BaseMotion::constant(-g));
      t.base_description = "load factor " + format_vec(t.load_factor_g) + " g";
      c.string("base_motion", "");
    } else {
      const std::string rel = c.string("base_motion");
      const std::string path = (std::filesystem::path(d.study_dir) / rel).lexically_normal().string();
      t.base = read_base_motion_csv(path);
      t.base_description = path;
      c.vec3("load_factor_g", Eigen::Vector3d::Zero());
    }
    t.payload = read_payload(c);
    t.pose = read_pose(c);
    if (const auto step = c.optional_map("servo_step")) {
      step->expect(servo_step_spec());
      loads::ServoStep s;
      s.at_s = step->number_in("at_s", 0.0, t.duration_s);
      s.pose = read_pose(*step);
      step->finish();
      t.servo_step = s;
    }
    t.plant = c.choice("plant", {"simbody", "fast"}, "simbody") == "fast" ? dynamics::PlantKind::kFast
                                                                          : dynamics::PlantKind::kSimbody;
    t.output_hz = c.number_in("output_hz", 1.0, 1e5, 1000.0);
    if (t.duration_s * t.output_hz > kMaxSamples) {
      c.fail("output_hz", fmt::format("at most {:g} output rows in all (duration_s x output_hz)", kMaxSamples));
    }
    t.factor_of_safety = c.schema_number("factor_of_safety", d.factor_of_safety);
    return std::make_unique<loads::TransientAnalysis>(t);
  }

  json to_json(const loads::Outcome& o) const override {
    const TransientOutcome& r = as_tr(o);
    const loads::TransientCase& in = r.input;
    json c;
    c["inputs"] = {{"duration_s", in.duration_s},
                   {"plant", dynamics::plant_name(in.plant)},
                   {"output_hz", in.output_hz},
                   {"payload_kg", in.payload.mass_kg},
                   {"pose", pose_json(in.pose)},
                   {"factor_of_safety", in.factor_of_safety}};
    if (in.base->is_constant()) c["inputs"]["load_factor_g"] = json_vec(in.load_factor_g);
    else c["inputs"]["base_motion"] = in.base_description;
    if (in.servo_step) c["inputs"]["servo_step"] = {{"at_s", in.servo_step->at_s}, {"pose", pose_json(in.servo_step->pose)}};
    if (r.samples.empty()) return c;
    const loads::TransientSample& f = r.samples.back();
    json servos = json::array();
    for (int i = 0; i < dynamics::kNumLegs; ++i) {
      servos.push_back({{"name", r.servo_peaks[i].name},
                        {"angle_rad", f.servo_rad[i]},
                        {"torque_Nm", f.torque_Nm[i]},
                        {"gear_torque_Nm", f.gear_torque_Nm[i]}});
    }
    c["final"] = {{"t_s", f.t_s},
                  {"pose", {{"plate_origin_m", json_vec(f.p_BP_B)}, {"plate_rpy_rad", json_vec(f.rpy_rad)},
                            {"servo_angles_rad", json_vec(f.servo_rad)}}},
                  {"servos", servos}};
    json ps = json::array(), pj = json::array();
    for (const auto& p : r.servo_peaks) {
      ps.push_back({{"name", p.name}, {"torque_Nm", p.torque_Nm}, {"at_s", p.at_s}, {"margin", json_number(p.margin)},
                    {"saturated_s", p.saturated_s}, {"max_deflection_rad", p.max_deflection_rad},
                    {"angle_range_rad", {p.min_angle_rad, p.max_angle_rad}}, {"beyond_travel", p.beyond_travel},
                    {"gear_torque_Nm", p.gear_torque_Nm}, {"gear_at_s", p.gear_at_s},
                    {"gear_strength_Nm", r.gear_strength_Nm}, {"gear_margin", json_number(p.gear_margin)}});
    }
    for (const auto& p : r.joint_peaks) pj.push_back({{"name", p.name}, {"force_N", p.force_N}, {"at_s", p.at_s}});
    c["peak"] = {{"servos", ps}, {"joints", pj}};
    c["samples_csv"] = csv_name(o);
    c["self_check"] = {{"against", r.self_check.against},
                       {"sampled", r.self_check.sampled},
                       {"worst_relative_difference", r.self_check.worst_relative_difference}};
    c["timing"] = {{"simulated_s", r.simulated_s},
                   {"wall_s", r.wall_s},
                   {"real_time_factor", r.simulated_s / std::max(r.wall_s, 1e-9)},
                   {"integrator_steps", r.integrator_steps}};
    return c;
  }

  doc::Block summary(const std::vector<const loads::Outcome*>& cases) const override {
    doc::Block b;
    b.heading(2, "Transients");
    b.paragraph("Forward dynamics with the servos driven by their position loops (torque, speed and dead band limits). "
                "Margins are the stall torque against the peak torque with the factor of safety.");
    doc::Table t{{"case", "plant", "load", "duration (s)", "peak servo torque (N m)", "margin", "saturated (s)",
                  "peak joint force (N)", "self-check", "real time", "result"},
                 {}};
    for (const loads::Outcome* o : cases) {
      const TransientOutcome& c = as_tr(*o);
      const std::vector<doc::Cell> first = {c.name, dynamics::plant_name(c.input.plant), c.input.base_description,
                                            fmt::format("{:g}", c.input.duration_s)};
      if (!c.ok()) {
        t.rows.push_back(error_row(first, c.error, t.header.size()));
        continue;
      }
      const auto& ws = *std::min_element(c.servo_peaks.begin(), c.servo_peaks.end(),
                                         [](const auto& a, const auto& b) { return a.margin < b.margin; });
      const auto& wj = *std::max_element(c.joint_peaks.begin(), c.joint_peaks.end(),
                                         [](const auto& a, const auto& b) { return a.force_N < b.force_N; });
      std::vector<doc::Cell> row = first;
      row.insert(row.end(), {fmt::format("{:.4f} ({}, {:.3f} s)", ws.torque_Nm, ws.name, ws.at_s), margin_text(ws.margin),
                             fmt::format("{:.3f}", ws.saturated_s), fmt::format("{:.2f} ({})", wj.force_N, wj.name),
                             fmt::format("{:.1e} vs {}", c.self_check.worst_relative_difference, c.self_check.against),
                             fmt::format("{:.0f}x", c.simulated_s / std::max(c.wall_s, 1e-9)), verdict_text(c.pass())});
      t.row(std::move(row));
    }
    b.table(std::move(t));
    return b;
  }

  doc::Block section(const loads::Outcome& o) const override {
    const TransientOutcome& c = as_tr(o);
    doc::Block b;
    b.heading(3, c.name);
    if (!c.ok()) return b.paragraph(error_text(c.error));
    b.paragraph(c.headline + ". Samples: " + doc::code(csv_name(o)) + ".");
    doc::Table servos{{"servo", "peak torque (N m)", "at (s)", "margin", "gear peak torque (N m)", "at (s)", "gear margin",
                       "saturated (s)", "max deflection (deg)", "final angle (deg)"},
                      {}};
    const loads::TransientSample& last = c.samples.back();
    for (int i = 0; i < dynamics::kNumLegs; ++i) {
      const auto& p = c.servo_peaks[i];
      servos.row({p.name, fmt::format("{:.4f}", p.torque_Nm), fmt::format("{:.3f}", p.at_s), margin_text(p.margin),
                  fmt::format("{:.4f}", p.gear_torque_Nm), fmt::format("{:.3f}", p.gear_at_s), margin_text(p.gear_margin),
                  fmt::format("{:.3f}", p.saturated_s), fmt::format("{:.3f}", rad_to_deg(p.max_deflection_rad)),
                  fmt::format("{:.3f}", rad_to_deg(last.servo_rad[i]))});
    }
    b.table(std::move(servos));
    doc::Table joint_peaks{{"joint", "peak force (N)", "at (s)"}, {}};
    for (const auto& p : c.joint_peaks) joint_peaks.row({p.name, fmt::format("{:.3f}", p.force_N), fmt::format("{:.3f}", p.at_s)});
    b.table(std::move(joint_peaks));
    std::vector<std::pair<double, std::string>> events;
    if (c.input.servo_step) events.push_back({c.input.servo_step->at_s, "servo step"});
    LinePlot torque = line_plot("Servo torque: motor (solid) and gear train (dashed)", "time (s)", "torque (N m)");
    LinePlot angle = line_plot("Servo angle and command", "time (s)", "angle (deg)");
    LinePlot plate = line_plot("Plate: heave from start (mm) and tilt (deg)", "time (s)", "mm / deg");
    LinePlot joints = line_plot("Joint forces", "time (s)", "|force| (N)");
    torque.x_markers = angle.x_markers = plate.x_markers = joints.x_markers = events;
    const double allowed = c.stall_torque_Nm / c.input.factor_of_safety;
    torque.y_lines = {{c.stall_torque_Nm, "stall"}, {-c.stall_torque_Nm, "-stall"}, {allowed, "stall / FoS"}, {-allowed, "-stall / FoS"}};
    const double z0 = c.samples.front().p_BP_B.z();
    for (int i = 0; i < dynamics::kNumLegs; ++i) {
      PlotSeries t, a, cmd;
      t.name = c.servo_peaks[i].name;
      a.name = c.servo_peaks[i].name;
      cmd.name = c.servo_peaks[i].name + " command";
      cmd.dashed = true;
      t.colour = a.colour = cmd.colour = i;
      PlotSeries g;
      g.name = c.servo_peaks[i].name + " gears";
      g.dashed = true;
      g.colour = i;
      for (const auto& s : c.samples) {
        g.x.push_back(s.t_s), g.y.push_back(s.gear_torque_Nm[i]);
        t.x.push_back(s.t_s), t.y.push_back(s.torque_Nm[i]);
        a.x.push_back(s.t_s), a.y.push_back(rad_to_deg(s.servo_rad[i]));
        cmd.x.push_back(s.t_s), cmd.y.push_back(rad_to_deg(s.command_rad[i]));
      }
      torque.series.push_back(std::move(t));
      torque.series.push_back(std::move(g));
      angle.series.push_back(std::move(a));
      angle.series.push_back(std::move(cmd));
    }
    PlotSeries heave, roll, pitch;
    heave.name = "heave (mm)";
    roll.name = "roll (deg)";
    pitch.name = "pitch (deg)";
    for (const auto& s : c.samples) {
      heave.x.push_back(s.t_s), heave.y.push_back(units::m_to_mm(s.p_BP_B.z() - z0));
      roll.x.push_back(s.t_s), roll.y.push_back(rad_to_deg(s.rpy_rad[0]));
      pitch.x.push_back(s.t_s), pitch.y.push_back(rad_to_deg(s.rpy_rad[1]));
    }
    plate.series = {heave, roll, pitch};
    for (int j = 0; j < dynamics::kNumJoints; ++j) {
      if (dynamics::joint_type(j) == dynamics::JointType::kElbow) continue;
      PlotSeries f;
      f.name = dynamics::joint_name(j);
      for (const auto& s : c.samples) f.x.push_back(s.t_s), f.y.push_back(s.joint_force_B_N[j].norm());
      joints.series.push_back(std::move(f));
    }
    for (const LinePlot* p : {&torque, &angle, &plate, &joints}) b.figure(svg_line_plot(*p));
    return b;
  }

  void files(const loads::Outcome& o, ReportFiles& f) const override {
    const TransientOutcome& c = as_tr(o);
    if (c.samples.empty()) return;
    std::string csv = "t_s,plate_x_m,plate_y_m,plate_z_m,roll_rad,pitch_rad,yaw_rad";
    for (int i = 1; i <= dynamics::kNumLegs; ++i)
      csv += fmt::format(",servo{0}_angle_rad,servo{0}_command_rad,servo{0}_rate_radps,servo{0}_torque_Nm,servo{0}_gear_torque_Nm", i);
    for (int j = 0; j < dynamics::kNumJoints; ++j) csv += fmt::format(",{0}_fx_N,{0}_fy_N,{0}_fz_N", dynamics::joint_name(j));
    csv += "\n";
    for (const auto& s : c.samples) {
      csv += fmt::format("{:.6f},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}", s.t_s, s.p_BP_B.x(), s.p_BP_B.y(), s.p_BP_B.z(),
                         s.rpy_rad.x(), s.rpy_rad.y(), s.rpy_rad.z());
      for (int i = 0; i < dynamics::kNumLegs; ++i)
        csv += fmt::format(",{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}", s.servo_rad[i], s.command_rad[i], s.rate_radps[i], s.torque_Nm[i],
                           s.gear_torque_Nm[i]);
      for (const auto& F : s.joint_force_B_N) csv += fmt::format(",{:.7g},{:.7g},{:.7g}", F.x(), F.y(), F.z());
      csv += "\n";
    }
    f.add(csv_name(o), std::move(csv));
  }
};
}  // namespace

const CaseKind& transient_kind() {
  static const TransientKind kind;
  return kind;
}

}  // namespace stewie::studies
