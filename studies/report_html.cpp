#include "studies/report_html.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "geometry/units.h"

namespace stewie::studies {
namespace {

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

// A horizontal bar chart: one group of bars per row, a vertical limit line (the allowable
// divided by the factor of safety), values past the line drawn red.
struct Bars {
  std::string title, unit;
  std::vector<std::string> rows;
  std::vector<std::vector<double>> values;  // per row, one bar per series
  std::vector<std::string> series;
  std::vector<double> limit;  // per row (same unit), <= 0 for none
};

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

std::string svg_bars(const Bars& b) {
  const double row_h = 14.0 * std::max<std::size_t>(1, b.series.size()) + 8.0;
  const double label_w = 190, plot_w = 520, top = 30;
  double vmax = 1e-12;
  for (std::size_t r = 0; r < b.rows.size(); ++r) {
    for (double v : b.values[r]) vmax = std::max(vmax, std::abs(v));
    vmax = std::max(vmax, b.limit[r]);
  }
  vmax *= 1.1;
  const double height = top + row_h * b.rows.size() + 30;
  std::string s = fmt::format(R"(<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" font-family="sans-serif" font-size="11">)",
                              label_w + plot_w + 90, height);
  s += fmt::format(R"(<text x="4" y="16" font-size="13" font-weight="bold">{}</text>)", escape(b.title));
  const char* colours[] = {"#3b6ea8", "#6a9fd4", "#9cc2e8"};
  for (std::size_t r = 0; r < b.rows.size(); ++r) {
    const double y0 = top + r * row_h;
    s += fmt::format(R"(<text x="{}" y="{}" text-anchor="end">{}</text>)", label_w - 6, y0 + row_h / 2 + 3, escape(b.rows[r]));
    for (std::size_t k = 0; k < b.values[r].size(); ++k) {
      const double v = std::abs(b.values[r][k]);
      const bool over = b.limit[r] > 0 && v > b.limit[r];
      const double w = plot_w * v / vmax;
      s += fmt::format(R"(<rect x="{}" y="{}" width="{:.1f}" height="12" fill="{}"><title>{} {}: {:.4g} {}</title></rect>)",
                       label_w, y0 + 4 + 14 * k, w, over ? "#c0392b" : colours[k % 3], escape(b.rows[r]),
                       escape(b.series[k]), b.values[r][k], escape(b.unit));
      s += fmt::format(R"(<text x="{:.1f}" y="{}">{:.3g}</text>)", label_w + w + 3, y0 + 14 + 14 * k, b.values[r][k]);
    }
    if (b.limit[r] > 0) {
      const double x = label_w + plot_w * b.limit[r] / vmax;
      s += fmt::format(R"(<line x1="{:.1f}" x2="{:.1f}" y1="{}" y2="{}" stroke="#222" stroke-dasharray="3,2"/>)", x, x, y0 + 2, y0 + row_h - 2);
    }
  }
  s += fmt::format(R"(<text x="{}" y="{}" fill="#444">{} ({}); dashed line: allowable / factor of safety; red: beyond it</text>)",
                   label_w, height - 8, escape(joined(b.series)),
                   escape(b.unit));
  return s + "</svg>";
}

}  // namespace

std::string report_html(const StudyReport& report) {
  const SplitCases split = split_cases(report);
  const auto& qs = split.quasi_static;
  const auto& cl = split.clearance;
  const int failed = split.failed;
  std::string h = R"(<!DOCTYPE html><html><head><meta charset="utf-8"><title>stewie: )" + escape(report.study.name) + R"(</title>
<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}table{border-collapse:collapse;margin:1em 0}
td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}th{background:#eee}td:first-child{text-align:left}
.pass{color:#1e7b34;font-weight:bold}.fail{color:#c0392b;font-weight:bold}.err{color:#8e44ad;font-weight:bold}</style></head><body>)";
  h += fmt::format("<h1>Study <code>{}</code>: <span class=\"{}\">{}</span></h1>", escape(report.study.name),
                   failed ? "fail" : "pass", failed ? fmt::format("FAIL ({} of {} cases)", failed, report.cases.size()) : "PASS");
  h += "<p>" + escape(report.study.description) + "</p>";
  h += fmt::format("<p>Robot <b>{}</b> (<code>{}</code>): moving mass {:.1f} g, {} DoF (Gruebler-Kutzbach {}). "
                   "Margin = allowable / (factor of safety &times; applied) &minus; 1; a case passes when every margin is &ge; 0.</p>",
                   escape(report.robot_name), escape(report.study.robot_path), units::kg_to_g(report.moving_mass_kg),
                   report.topology.dof, report.topology.gruebler_dof);
  if (!qs.empty()) {
    h += "<h2>Load cases</h2><table><tr><th>case</th><th>load factor (g)</th><th>payload (kg)</th><th>max servo torque (N m)</th>"
         "<th>servo margin</th><th>plate load (N)</th><th>capacity margin</th><th>worst joint (N)</th><th>result</th></tr>";
    Bars torque{"Servo torque per case", "N m", {}, {}, {"leg1", "leg2", "leg3"}, {}};
    Bars load{"Plate load per case", "N", {}, {}, {"legs on plate"}, {}};
    for (const auto* c : qs) {
      const Eigen::Vector3d n = c->input.gravity_B_mps2 / units::kStandardGravity_mps2;
      if (!c->ok) {
        h += fmt::format("<tr><td>{}</td><td>[{:g}, {:g}, {:g}]</td><td>{:g}</td><td colspan=5>{}</td><td class=err>ERROR</td></tr>",
                         escape(c->input.name), n.x(), n.y(), n.z(), c->input.payload_kg, escape(c->error));
        continue;
      }
      const auto* ws = &weakest_servo(*c);
      const double worst = most_loaded_joint(*c).force_B_N.norm();
      h += fmt::format("<tr><td>{}</td><td>[{:g}, {:g}, {:g}]</td><td>{:g}</td><td>{:.4f} ({})</td><td>{}</td><td>{:.2f}</td>"
                       "<td>{}</td><td>{:.2f}</td><td class={}>{}</td></tr>",
                       escape(c->input.name), n.x(), n.y(), n.z(), c->input.payload_kg, ws->torque_Nm, ws->name,
                       format_margin(ws->margin), c->capacity.applied_N, format_margin(c->capacity.margin), worst,
                       c->pass ? "pass" : "fail", c->pass ? "pass" : "FAIL");
      torque.rows.push_back(c->input.name);
      torque.values.push_back({c->servos[0].torque_Nm, c->servos[1].torque_Nm, c->servos[2].torque_Nm});
      torque.limit.push_back(c->servos[0].stall_torque_Nm / c->input.factor_of_safety);
      load.rows.push_back(c->input.name);
      load.values.push_back({c->capacity.applied_N});
      load.limit.push_back(c->capacity.allowable_N / c->input.factor_of_safety);
    }
    h += "</table>";
    if (!torque.rows.empty()) h += "<p>" + svg_bars(torque) + "</p><p>" + svg_bars(load) + "</p>";
  }
  if (!cl.empty()) {
    h += "<h2>Clearance</h2><table><tr><th>case</th><th>poses (unreachable)</th><th>min clearance (mm)</th><th>between</th>"
         "<th>roll / pitch / heave</th><th>allowable (mm)</th><th>result</th></tr>";
    for (const auto* c : cl) {
      if (!c->ok) {
        h += fmt::format("<tr><td>{}</td><td colspan=5>{}</td><td class=err>ERROR</td></tr>", escape(c->input.name), escape(c->error));
        continue;
      }
      h += fmt::format("<tr><td>{}</td><td>{} ({})</td><td>{}{:.3f}</td><td>{} / {}</td><td>{:.2f}&deg; / {:.2f}&deg; / {:.2f} mm</td>"
                       "<td>{:.2f}</td><td class={}>{}</td></tr>",
                       escape(c->input.name), c->poses_checked, c->poses_unreachable, c->interference ? "INTERFERENCE " : "",
                       c->min_clearance_m * 1e3, escape(c->part_a), escape(c->part_b), units::rad_to_deg(c->worst_rpy_rad[0]),
                       units::rad_to_deg(c->worst_rpy_rad[1]), c->worst_heave_m * 1e3, c->input.allowable_m * 1e3,
                       c->pass ? "pass" : "fail", c->pass ? "pass" : "FAIL");
    }
    h += "</table>";
  }
  for (const auto* c : qs) {
    if (!c->ok) continue;
    h += fmt::format("<h3>{}</h3><table><tr><th>joint</th><th>F<sub>x</sub></th><th>F<sub>y</sub></th><th>F<sub>z</sub></th>"
                     "<th>|F| (N)</th><th>M<sub>x</sub></th><th>M<sub>y</sub></th><th>M<sub>z</sub> (N m)</th></tr>",
                     escape(c->input.name));
    for (const auto& j : c->joints) {
      h += fmt::format("<tr><td>{}</td><td>{:.3f}</td><td>{:.3f}</td><td>{:.3f}</td><td>{:.3f}</td><td>{:.4f}</td><td>{:.4f}</td><td>{:.4f}</td></tr>",
                       j.name, j.force_B_N.x(), j.force_B_N.y(), j.force_B_N.z(), j.force_B_N.norm(), j.moment_B_Nm.x(),
                       j.moment_B_Nm.y(), j.moment_B_Nm.z());
    }
    h += "</table>";
  }
  return h + "<p style=\"color:#666\">Base frame, SI units. Frames and signs: docs/conventions.md.</p></body></html>\n";
}

}  // namespace stewie::studies
