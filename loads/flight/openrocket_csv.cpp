// OpenRocket's CSV export, read exactly as OpenRocket writes it (checked against exports of
// OpenRocket 13.05 to 23.09):
//   - comment lines (#, %, // or ;), the last one before the data naming the columns,
//     "Name (unit)", in UTF-8: m/s², °, kg·m², and a zero-width space as the unit of
//     coefficients; a byte-order mark may start the file;
//   - event lines between data rows: "# Event BURNOUT occurred at t=3.3 seconds";
//   - NaN where a quantity is undefined (orientation and rates under a parachute, for one);
//   - irregular time steps, printed rounded: near events OpenRocket steps a few ms at a time
//     but prints the time to 0.01 s, so consecutive rows often print the same time. The true
//     step is in the "Simulation time step (s)" column when it is exported: each row's step is
//     the one taken from it to the next row (RK4SimulationStepper stores a row at the start of
//     its step; older exports print the times unrounded and show it).
// Fields are separated by commas, semicolons or tabs (the export's choice).
//
// What is built from it (docs/flight.md):
//   specific force  f_W = a_W + g z_W with a_W = (lateral acceleration along the direction of
//                   the horizontal acceleration, vertical acceleration); that direction comes
//                   from a quadratic fit of the east/north positions over +-0.25 s (OpenRocket
//                   writes only the magnitude), or the rocket's azimuth when the file has no
//                   positions;
//   attitude        the rocket axis from the vertical (zenith) and lateral (azimuth)
//                   orientation, carried from sample to sample by the smallest rotation, and
//                   rolled about itself by the integral of the roll rate;
//   body rates      from the attitude (FlightProfile::from_attitude). Pitch and yaw rates are
//                   not needed (OpenRocket's signs for them depend on the version).
// NaN: an orientation holds its last defined value (its first one before it is defined); a
// roll rate counts as zero; an acceleration is interpolated between its defined neighbours.
// Each such span is listed in the profile's notes.
// Times: every row is kept. Rows that print the same time get their true times back from the
// step column (each step added to the previous row's time, as long as that stays within the
// printed time's rounding; otherwise the printed time is taken again), or, without it, are
// spread evenly up to the next printed time.
// The pad: rows at or before lift-off (the LIFTOFF event, else LAUNCH, else the first row) are
// the rocket at rest on its rail, whatever they say (OpenRocket writes the rail's reaction
// badly there: a real export has -4.07 m/s^2 of vertical acceleration in its first row): a
// specific force of 1 g straight up (the ground's reaction; its component along a 6 deg rail is
// g cos 6 deg), no rotation, the rail's attitude. The notes say what was replaced.
// The clock is the file's: t = 0 is its first row (OpenRocket's launch).

#include <array>
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "geometry/units.h"
#include "geometry/input_file.h"
#include "loads/flight/flight_profile.h"

namespace stewie::loads {
namespace {
using Eigen::AngleAxisd;
using Eigen::Quaterniond;
using Eigen::Vector3d;

[[noreturn]] void fail(const std::string& path, std::size_t line, const std::string& what) {
  throw std::invalid_argument(fmt::format("{}:{}: {}", path, line, what));
}

// Drops what OpenRocket and editors put into text that is not visible: the byte-order mark,
// zero-width spaces and joiners, the word joiner; a no-break space becomes a space.
std::string clean(const std::string& in) {
  std::string out;
  out.reserve(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    const auto c = static_cast<unsigned char>(in[i]);
    auto next = [&](std::size_t k) { return i + k < in.size() ? static_cast<unsigned char>(in[i + k]) : 0; };
    if (c == 0xEF && next(1) == 0xBB && next(2) == 0xBF) { i += 2; continue; }                    // U+FEFF
    if (c == 0xE2 && next(1) == 0x80 && next(2) >= 0x8B && next(2) <= 0x8D) { i += 2; continue; }  // U+200B..D
    if (c == 0xE2 && next(1) == 0x81 && next(2) == 0xA0) { i += 2; continue; }                    // U+2060
    if (c == 0xC2 && next(1) == 0xA0) { out += ' '; ++i; continue; }                              // U+00A0
    if (c == '\r') continue;
    out += static_cast<char>(c);
  }
  return out;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

bool is_comment(const std::string& s, char sep) {
  const std::string t = trim(s);
  return !t.empty() && (t[0] == '#' || t[0] == '%' || t.rfind("//", 0) == 0 || (t[0] == ';' && sep != ';'));
}
std::string strip_comment(const std::string& s) {
  std::string t = trim(s);
  if (t.rfind("//", 0) == 0) return trim(t.substr(2));
  return trim(t.substr(1));
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(trim(cur));
  return out;
}

// "Vertical orientation (zenith) (°)" -> {"Vertical orientation (zenith)", "°"}: the unit is in
// the last parentheses.
std::pair<std::string, std::string> name_and_unit(const std::string& header) {
  const std::string h = trim(header);
  const auto open = h.rfind('(');
  if (open == std::string::npos || h.back() != ')') return {h, ""};
  return {trim(h.substr(0, open)), trim(h.substr(open + 1, h.size() - open - 2))};
}

enum class Quantity { kTime, kLength, kAcceleration, kAngle, kRate };
const char* quantity_units(Quantity q) {
  switch (q) {
    case Quantity::kTime: return "s, ms, min";
    case Quantity::kLength: return "m, mm, cm, km, in, ft, yd, mi, nmi";
    case Quantity::kAcceleration: return "m/s², ft/s², G";
    case Quantity::kAngle: return "°, rad, arcmin";
    case Quantity::kRate: return "rad/s, °/s, r/s, rpm";
  }
  return "";
}
// SI per one of the unit, as OpenRocket defines its units (core/unit/UnitGroup.java).
std::optional<double> unit_scale(Quantity q, std::string u) {
  for (const char* sq : {"²", "^2"}) {
    const auto p = u.find(sq);
    if (p != std::string::npos) u = u.substr(0, p) + "2" + u.substr(p + std::string(sq).size());
  }
  // units.h has the factors stewie uses elsewhere; the rest are used here only.
  const double deg = units::deg_to_rad(1.0);
  static const std::map<std::string, double> time{{"s", 1.0}, {"ms", units::ms_to_s(1.0)}, {"min", 60.0}};
  static const std::map<std::string, double> length{{"m", 1.0},       {"mm", units::mm_to_m(1.0)},    {"cm", 1e-2},
                                                    {"km", 1e3},      {"in", units::in_to_m(1.0)},  {"ft", units::ft_to_m(1.0)},
                                                    {"yd", 0.9144},   {"mi", 1609.344}, {"nmi", 1852.0}};
  static const std::map<std::string, double> accel{{"m/s2", 1.0}, {"ft/s2", units::ft_to_m(1.0)}, {"G", units::kStandardGravity_mps2},
                                                   {"g", units::kStandardGravity_mps2}};
  const std::map<std::string, double> angle{{"°", deg}, {"deg", deg}, {"rad", 1.0}, {"arcmin", 1.0 / 3437.74677078}};
  const std::map<std::string, double> rate{{"rad/s", 1.0}, {"°/s", deg}, {"deg/s", deg}, {"r/s", units::rev_to_rad(1.0)},
                                           {"rpm", units::rpm_to_radps(1.0)}};
  const std::map<std::string, double>* table = q == Quantity::kTime ? &time
                                               : q == Quantity::kLength ? &length
                                               : q == Quantity::kAcceleration ? &accel
                                               : q == Quantity::kAngle ? &angle
                                                                       : &rate;
  const auto it = table->find(u);
  if (it == table->end()) return std::nullopt;
  return it->second;
}

struct Column {
  int index = -1;  ///< in the file's fields
  int slot = -1;   ///< in a Row's kept values
  double scale = 1.0;
  std::string header;
  bool present() const { return index >= 0; }
};

// The standard names (and older ones) of the columns used.
struct Columns {
  Column time, time_step, altitude, vertical_accel, lateral_accel, zenith, azimuth, roll_rate, east, north, gravity;
};

double parse_number(const std::string& s, bool* ok) {
  *ok = true;
  if (s == "NaN" || s == "nan" || s == "NAN") return std::nan("");
  if (s == "Infinity" || s == "∞") return INFINITY;
  if (s == "-Infinity" || s == "-∞") return -INFINITY;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size()) *ok = false;
  return v;
}

// One data row: only the values of the columns used (an export has 50 and more), so memory
// stays a small fraction of the file's size.
struct Row {
  std::size_t line = 0;
  std::array<double, 11> v{};  // by Column::slot
  double time_half_resolution_s = 0.0;  ///< half the last printed digit of the time
};

// Half of the last digit a number is printed to, in its own units: "182.51" -> 0.005,
// "1.5e-3" -> 0.05e-3, "3" -> 0.5.
double half_resolution(const std::string& s) {
  const auto e = s.find_first_of("eE");
  const std::string mantissa = s.substr(0, e);
  const int exponent = e == std::string::npos ? 0 : std::atoi(s.c_str() + e + 1);
  const auto dot = mantissa.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(mantissa.size() - dot - 1);
  return 0.5 * std::pow(10.0, exponent - decimals);
}

// Fills NaN entries of one column: `hold` keeps the last defined value (the first one before
// any), otherwise linear interpolation between defined neighbours. Returns the NaN spans.
std::vector<std::pair<double, double>> fill(std::vector<double>& x, const std::vector<double>& t, bool hold) {
  std::vector<std::pair<double, double>> spans;
  const std::size_t n = x.size();
  std::size_t first = 0;
  while (first < n && !std::isfinite(x[first])) ++first;
  if (first == n) return {{t.front(), t.back()}};
  for (std::size_t k = 0; k < n;) {
    if (std::isfinite(x[k])) {
      ++k;
      continue;
    }
    std::size_t e = k;
    while (e < n && !std::isfinite(x[e])) ++e;
    spans.emplace_back(t[k], t[e - 1]);
    for (std::size_t j = k; j < e; ++j) {
      if (k == 0) x[j] = x[first];
      else if (hold || e == n) x[j] = x[k - 1];
      else x[j] = x[k - 1] + (x[e] - x[k - 1]) * (t[j] - t[k - 1]) / (t[e] - t[k - 1]);
    }
    k = e;
  }
  return spans;
}

struct TimeRebuild {
  std::size_t reanchored = 0;  ///< rows whose steps left the printed time's rounding
  bool forward = true;         ///< a row's step is the one to the next row
};

// The true times of rows whose times are printed rounded (`half`: half the last printed digit),
// non-decreasing. With steps (`step`, NaN where absent): each row's time is the previous one's
// plus the step between them, as long as that stays within the printed time's rounding;
// otherwise the printed time itself. Which row carries the step between two rows is taken from
// the file: the convention whose steps best match the printed differences (OpenRocket's is the
// first row's, the step taken from it). Without a step, the rows that print one time are spread
// evenly from it up to the next printed time (the last time's rows over its last digit).
TimeRebuild rebuild_times(const std::vector<double>& printed, const std::vector<double>& half,
                          const std::vector<double>& step, std::vector<double>* t_out) {
  const std::size_t n = printed.size();
  TimeRebuild r;
  double err_forward = 0.0, err_backward = 0.0;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double d = printed[k + 1] - printed[k];
    if (d > 0.0 && std::isfinite(step[k]) && std::isfinite(step[k + 1])) {
      err_forward += std::abs(d - step[k]);
      err_backward += std::abs(d - step[k + 1]);
    }
  }
  r.forward = err_forward <= err_backward;
  std::vector<double>& t = *t_out;
  t.assign(n, 0.0);
  t[0] = printed[0];
  for (std::size_t k = 1; k < n; ++k) {
    const double s = r.forward ? step[k - 1] : step[k];
    if (std::isfinite(s) && s > 0.0) {
      const double candidate = t[k - 1] + s;
      const double slack = 1e-9 * (1.0 + std::abs(printed[k]));
      if (std::abs(candidate - printed[k]) <= half[k] + slack) {
        t[k] = candidate;
        continue;
      }
      ++r.reanchored;
    }
    if (printed[k] > t[k - 1]) {
      t[k] = printed[k];
      continue;
    }
    // Spread what is left of this printed time's rows evenly up to the next printed time.
    std::size_t last = k;
    while (last + 1 < n && printed[last + 1] == printed[k]) ++last;
    const double next = last + 1 < n ? printed[last + 1] : printed[k] + 2.0 * half[k];
    t[k] = t[k - 1] + (next - t[k - 1]) / static_cast<double>(last - k + 2);
  }
  return r;
}

std::string spans_text(const std::vector<std::pair<double, double>>& spans) {
  std::string s;
  for (std::size_t i = 0; i < spans.size() && i < 4; ++i) s += fmt::format("{}{:.3f}-{:.3f} s", i ? ", " : "", spans[i].first, spans[i].second);
  if (spans.size() > 4) s += fmt::format(" and {} more", spans.size() - 4);
  return s;
}
}  // namespace

FlightProfile read_openrocket_csv(const std::string& path) {
  try {
    geometry::check_text_file(path, geometry::kMaxTableBytes, "OpenRocket CSV");
  } catch (const geometry::InputFileError& e) {
    throw std::invalid_argument(e.what());
  }
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the OpenRocket CSV file");
  // Lines stream: only those before the first data row are held, to find the separator (the
  // first data line's: comma, semicolon or tab) before the header is split.
  std::vector<std::string> head;
  std::string first_data;
  for (std::string l; std::getline(in, l);) {
    head.push_back(clean(l));
    const std::string t = trim(head.back());
    if (t.empty() || t[0] == '#' || t[0] == '%' || t.rfind("//", 0) == 0) continue;
    first_data = t;
    break;
  }
  char sep = ',';
  if (first_data.find('\t') != std::string::npos && first_data.find(',') == std::string::npos) sep = '\t';
  else if (first_data.find(';') != std::string::npos && first_data.find(',') == std::string::npos) sep = ';';
  // A European locale's spreadsheet writes "1,5;2,25": a ';' separator with decimal commas.
  if (sep == ',' && first_data.find(';') != std::string::npos) {
    fail(path, head.size(), "the values are separated by ';' and use decimal commas (a spreadsheet's export in such a "
                            "locale): export from OpenRocket itself, or save as CSV with '.' as the decimal point");
  }

  const std::regex event_re(R"(Event\s+([A-Za-z_]+)\s+occurred\s+at\s+t\s*=\s*([-+0-9.eE]+))");
  std::vector<std::string> header;
  std::size_t header_line = 0;
  std::vector<std::pair<std::string, double>> raw_events;
  std::vector<Row> rows;
  Columns c;
  bool columns_known = false;
  std::vector<int> slot_of;  // a field's slot in a Row, -1 when unused
  auto resolve = [&](std::size_t line_no) {
    // Map the header's names to the columns this reader uses, with their units.
    auto find = [&](std::initializer_list<const char*> names, Quantity q, Column* col) {
      for (std::size_t i = 0; i < header.size(); ++i) {
        const auto [name, unit] = name_and_unit(header[i]);
        for (const char* n : names) {
          if (name == n) {
            const auto s = unit_scale(q, unit);
            if (!s) {
              fail(path, header_line, fmt::format("column {} '{}': unit '{}' is not one OpenRocket writes for it (expected {})",
                                                  i + 1, header[i], unit, quantity_units(q)));
            }
            col->index = static_cast<int>(i);
            col->scale = *s;
            col->header = header[i];
            return;
          }
        }
      }
    };
    find({"Time"}, Quantity::kTime, &c.time);
    find({"Simulation time step"}, Quantity::kTime, &c.time_step);
    find({"Altitude"}, Quantity::kLength, &c.altitude);
    find({"Vertical acceleration"}, Quantity::kAcceleration, &c.vertical_accel);
    find({"Lateral acceleration"}, Quantity::kAcceleration, &c.lateral_accel);
    find({"Vertical orientation (zenith)"}, Quantity::kAngle, &c.zenith);
    find({"Lateral orientation (azimuth)"}, Quantity::kAngle, &c.azimuth);
    find({"Roll rate"}, Quantity::kRate, &c.roll_rate);
    find({"Position East of launch", "Position upwind"}, Quantity::kLength, &c.east);
    find({"Position North of launch", "Position parallel to wind"}, Quantity::kLength, &c.north);
    find({"Gravitational acceleration"}, Quantity::kAcceleration, &c.gravity);
    const std::pair<const Column*, const char*> required[] = {{&c.time, "Time (s)"},
                                                              {&c.vertical_accel, "Vertical acceleration (m/s²)"},
                                                              {&c.zenith, "Vertical orientation (zenith) (°)"},
                                                              {&c.azimuth, "Lateral orientation (azimuth) (°)"}};
    for (const auto& [col, name] : required) {
      if (!col->present()) {
        fail(path, header_line ? header_line : line_no,
             fmt::format("no column '{}' in the header{}: export it from OpenRocket (Export data: select it, with field "
                         "descriptions)",
                         name, header.empty() ? " (no header line: enable 'Include field descriptions')" : ""));
      }
    }
    // Each used column's slot in a Row.
    slot_of.assign(header.size(), -1);
    int slot = 0;
    for (Column* col : {&c.time, &c.time_step, &c.altitude, &c.vertical_accel, &c.lateral_accel, &c.zenith, &c.azimuth,
                        &c.roll_rate, &c.east, &c.north, &c.gravity}) {
      if (col->present()) slot_of[col->index] = col->slot = slot++;
    }
    columns_known = true;
  };

  std::size_t line_no = 0;
  std::string l;
  auto next_line = [&]() {
    if (line_no < head.size()) return l = head[line_no++], true;
    std::string raw;
    if (!std::getline(in, raw)) return false;
    ++line_no;
    l = clean(raw);
    return true;
  };
  while (next_line()) {
    if (trim(l).empty()) continue;
    if (is_comment(l, sep)) {
      const std::string body = strip_comment(l);
      std::smatch m;
      if (std::regex_search(body, m, event_re)) {
        bool ok = false;
        const double t = parse_number(m[2].str(), &ok);
        if (!ok || !std::isfinite(t)) fail(path, line_no, "an event line with an unreadable time: '" + body + "'");
        raw_events.emplace_back(m[1].str(), t);
      } else if (!columns_known && body.find(sep) != std::string::npos && body.find("Time") != std::string::npos) {
        header = split(body, sep);
        header_line = line_no;
      }
      continue;
    }
    if (!columns_known) resolve(line_no);
    const std::vector<std::string> fields = split(l, sep);
    if (fields.size() != header.size()) {
      fail(path, line_no, fmt::format("{} fields, but the header (line {}) names {} columns", fields.size(), header_line,
                                      header.size()));
    }
    Row r;
    r.line = line_no;
    for (std::size_t k = 0; k < fields.size(); ++k) {
      bool ok = false;
      const double v = parse_number(fields[k], &ok);
      if (!ok) fail(path, line_no, fmt::format("column {} '{}': '{}' is not a number", k + 1, header[k], fields[k]));
      if (slot_of[k] >= 0) r.v[slot_of[k]] = v;
    }
    r.time_half_resolution_s = half_resolution(fields[c.time.index]) * c.time.scale;
    rows.push_back(std::move(r));
  }
  if (!columns_known) fail(path, line_no, "no data rows");

  // Time: must not go back. Every row is kept; rows that print the same time get their true
  // times back (rebuild_times).
  auto value = [](const Row& r, const Column& col) { return col.present() ? r.v[col.slot] * col.scale : std::nan(""); };
  const std::vector<Row>& kept = rows;
  std::size_t repeated = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Row& r = rows[k];
    const double t = value(r, c.time);
    if (!std::isfinite(t)) fail(path, r.line, fmt::format("column {} '{}': the time is not a number", c.time.index + 1, c.time.header));
    if (k == 0) continue;
    const double t_prev = value(rows[k - 1], c.time);
    if (t < t_prev) {
      fail(path, r.line, fmt::format("column {} '{}': time {} s comes before the previous row's {} s (line {})",
                                     c.time.index + 1, c.time.header, t, t_prev, rows[k - 1].line));
    }
    repeated += t == t_prev;
  }
  if (rows.size() < 2 || value(rows.back(), c.time) == value(rows.front(), c.time)) {
    fail(path, rows.empty() ? line_no : rows.back().line, "fewer than two distinct times");
  }

  const std::size_t n = kept.size();
  std::vector<double> printed(n), half(n), step(n), t(n), az(n), ah(n), zen(n), azi(n), roll(n), east(n), north(n), g(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Row& r = kept[k];
    printed[k] = value(r, c.time);
    half[k] = r.time_half_resolution_s;
    step[k] = value(r, c.time_step);
    az[k] = value(r, c.vertical_accel);
    ah[k] = c.lateral_accel.present() ? value(r, c.lateral_accel) : 0.0;
    zen[k] = value(r, c.zenith);
    azi[k] = value(r, c.azimuth);
    roll[k] = c.roll_rate.present() ? value(r, c.roll_rate) : 0.0;
    east[k] = value(r, c.east);
    north[k] = value(r, c.north);
    g[k] = c.gravity.present() ? value(r, c.gravity) : units::kStandardGravity_mps2;
  }
  std::vector<std::string> notes;
  const TimeRebuild rebuilt = rebuild_times(printed, half, step, &t);
  notes.push_back(fmt::format("{}: {} rows, {} to {} s", path, n, t.front(), t.back()));
  if (repeated) {
    notes.push_back(
        c.time_step.present()
            ? fmt::format("{} rows print the same time as the row before (the time is rounded): every row kept, the true "
                          "times rebuilt from '{}' ({} rows taken at their printed time where the steps left its rounding)",
                          repeated, c.time_step.header, rebuilt.reanchored)
            : fmt::format("{} rows print the same time as the row before (the time is rounded) and the file has no "
                          "'Simulation time step' column: every row kept, spread evenly up to the next printed time",
                          repeated));
  }
  auto fill_note = [&](std::vector<double>& x, const Column& col, bool hold, const char* rule) {
    const auto spans = fill(x, t, hold);
    if (spans.size() == 1 && spans[0].first == t.front() && spans[0].second == t.back() && !std::isfinite(x[0])) {
      fail(path, kept.front().line, fmt::format("column {} '{}' is NaN in every row", col.index + 1, col.header));
    }
    if (!spans.empty()) notes.push_back(fmt::format("'{}' NaN at {}: {}", col.header, spans_text(spans), rule));
  };
  fill_note(az, c.vertical_accel, false, "interpolated");
  if (c.lateral_accel.present()) fill_note(ah, c.lateral_accel, false, "interpolated");
  else notes.push_back("no 'Lateral acceleration' column: taken as zero");
  fill_note(zen, c.zenith, true, "held at the last defined orientation");
  fill_note(azi, c.azimuth, true, "held at the last defined orientation");
  if (c.roll_rate.present()) {
    std::vector<std::pair<double, double>> spans;
    bool in_span = false;
    for (std::size_t k = 0; k < n; ++k) {
      if (std::isfinite(roll[k])) {
        in_span = false;
        continue;
      }
      if (!in_span) spans.emplace_back(t[k], t[k]);
      spans.back().second = t[k];
      in_span = true;
      roll[k] = 0.0;
    }
    if (!spans.empty()) notes.push_back(fmt::format("'{}' NaN at {}: taken as zero", c.roll_rate.header, spans_text(spans)));
  } else {
    notes.push_back("no 'Roll rate' column: no spin");
  }
  for (double& x : g) if (!std::isfinite(x)) x = units::kStandardGravity_mps2;

  // The direction of the horizontal acceleration: a quadratic fit of the positions over +-0.25 s.
  const bool positions = c.east.present() && c.north.present();
  if (positions) {
    fill(east, t, false);
    fill(north, t, false);
    notes.push_back("the horizontal acceleration's direction from the east/north positions (quadratic fit over +-0.25 s)");
  } else {
    notes.push_back("no east/north positions: the horizontal acceleration taken along the rocket's azimuth");
  }
  std::vector<Vector3d> f_W(n);
  std::vector<Quaterniond> q(n);
  Eigen::Vector2d dir_prev(1, 0);
  std::size_t lo = 0, hi = 0;
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::Vector2d dir(std::cos(azi[k]), std::sin(azi[k]));
    if (positions) {
      while (t[lo] < t[k] - 0.25) ++lo;
      while (hi + 1 < n && t[hi + 1] <= t[k] + 0.25) ++hi;
      if (hi - lo >= 2) {
        // Least squares of x = a + b s + c s^2 over the window (s = t - t_k).
        Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
        Eigen::Vector3d be = Eigen::Vector3d::Zero(), bn = Eigen::Vector3d::Zero();
        for (std::size_t j = lo; j <= hi; ++j) {
          const double s = t[j] - t[k];
          const Eigen::Vector3d phi(1.0, s, s * s);
          A += phi * phi.transpose();
          be += phi * east[j];
          bn += phi * north[j];
        }
        const Eigen::Vector2d a2(A.ldlt().solve(be)[2], A.ldlt().solve(bn)[2]);
        dir = a2.norm() > 1e-6 ? Eigen::Vector2d(a2.normalized()) : dir_prev;
      } else {
        dir = dir_prev;
      }
    }
    dir_prev = dir;
    f_W[k] = Vector3d(ah[k] * dir.x(), ah[k] * dir.y(), az[k] + g[k]);
  }
  // The pad: at rest on the rail up to lift-off, whatever the rows say.
  {
    double t_liftoff = printed.front();
    std::string by = "the first row (no LIFTOFF or LAUNCH event)";
    for (const char* name : {"LAUNCH", "LIFTOFF"}) {
      for (const auto& [e, te] : raw_events) {
        if (e == name) {
          t_liftoff = te;
          by = fmt::format("the {} event at {} s", name, te);
          break;
        }
      }
    }
    std::size_t last = 0;  // the last pad row (its time, rebuilt, at or before lift-off)
    while (last + 1 < n && t[last + 1] <= t_liftoff + 1e-9 * (1.0 + std::abs(t_liftoff))) ++last;
    double az_lo = az[0], az_hi = az[0], ah_max = 0.0;
    for (std::size_t k = 0; k <= last; ++k) {
      az_lo = std::min(az_lo, az[k]), az_hi = std::max(az_hi, az[k]), ah_max = std::max(ah_max, std::abs(ah[k]));
      f_W[k] = Vector3d(0.0, 0.0, g[k]);
      zen[k] = zen[last], azi[k] = azi[last], roll[k] = 0.0;
    }
    notes.push_back(fmt::format(
        "the pad: {} row{} up to {} ({} to {} s) taken at rest on the rail: 1 g straight up, no rotation, the rail's "
        "attitude (the file had vertical acceleration {:.4g} to {:.4g} m/s^2 and lateral up to {:.4g} m/s^2 there)",
        last + 1, last ? "s" : "", by, t.front(), t[last], az_lo, az_hi, ah_max));
  }
  // Attitude: the axis from the orientation; parallel transport plus the integrated roll.
  for (std::size_t k = 0; k < n; ++k) {
    const Vector3d axis(std::cos(zen[k]) * std::cos(azi[k]), std::cos(zen[k]) * std::sin(azi[k]), std::sin(zen[k]));
    if (k == 0) {
      q[0] = Quaterniond::FromTwoVectors(Vector3d::UnitZ(), axis);
      continue;
    }
    const Vector3d prev = q[k - 1] * Vector3d::UnitZ();
    Quaterniond qk = Quaterniond::FromTwoVectors(prev, axis) * q[k - 1];
    const double droll = 0.5 * (roll[k] + roll[k - 1]) * (t[k] - t[k - 1]);
    q[k] = (qk * Quaterniond(AngleAxisd(droll, Vector3d::UnitZ()))).normalized();
  }

  FlightProfile p = FlightProfile::from_attitude("openrocket", path, t, q, f_W);
  // Events, in OpenRocket's names, to the phases'.
  int deployments = 0;
  for (const auto& [name, te] : raw_events) deployments += name == "RECOVERY_DEVICE_DEPLOYMENT";
  bool has_liftoff = false;
  for (const auto& [name, te] : raw_events) has_liftoff = has_liftoff || name == "LIFTOFF";
  int deployment = 0;
  std::vector<std::string> used;
  for (const auto& [name, te] : raw_events) {
    std::string ours;
    if (name == "LIFTOFF" || (name == "LAUNCH" && !has_liftoff)) ours = "liftoff";
    else if (name == "LAUNCHROD") ours = "rail_exit";
    else if (name == "BURNOUT") ours = "burnout";
    else if (name == "APOGEE") ours = "apogee";
    else if (name == "RECOVERY_DEVICE_DEPLOYMENT") ours = (++deployment == 1 && deployments > 1) ? "drogue" : "main";
    else if (name == "GROUND_HIT") ours = "ground_hit";
    if (ours.empty()) continue;
    p.add_event({ours, te, "OpenRocket event " + name});
    used.push_back(fmt::format("{} at {} s as {}", name, te, ours));
  }
  std::string u;
  for (const auto& s : used) u += (u.empty() ? "" : "; ") + s;
  notes.push_back(used.empty() ? "no events in the file: one phase" : "events used: " + u);
  for (auto& nt : notes) p.notes().push_back(std::move(nt));
  return p;
}

}  // namespace stewie::loads
