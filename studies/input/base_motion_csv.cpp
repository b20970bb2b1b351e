// The one reader of base-motion CSV files (a transient's base_motion, a flight's csv profile).
#include "studies/input/base_motion_csv.h"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "geometry/input_file.h"
#include "geometry/units.h"
#include "studies/input/config.h"

namespace stewie::studies {

std::shared_ptr<const dynamics::BaseMotion> read_base_motion_csv(const std::string& path) {
  try {
    geometry::check_text_file(path, geometry::kMaxTableBytes, "base-motion CSV");
  } catch (const geometry::InputFileError& e) {
    throw InputError(e.what());
  }
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open the base-motion file", path));
  std::vector<dynamics::BaseSample> samples;
  std::string line;
  int line_no = 0;
  bool header_allowed = true;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    double v[7];
    int bad_column = -1;
    if (cells.size() == 1 && line.find(';') != std::string::npos) {
      throw InputError(fmt::format("{}:{}: the values are separated by ';' (a spreadsheet's export in a locale with decimal "
                                   "commas?): stewie reads comma-separated values with a decimal point, 7 columns (t_s, ax, "
                                   "ay, az, wx, wy, wz)",
                                   path, line_no));
    }
    if (cells.size() != 7) {
      if (header_allowed && !std::isdigit(static_cast<unsigned char>(line[first])) && line[first] != '-' && line[first] != '.') {
        header_allowed = false;  // a header line: names, not numbers
        continue;
      }
      throw InputError(fmt::format("{}:{}: expected 7 columns (t_s, ax, ay, az, wx, wy, wz), found {}", path, line_no,
                                   cells.size()));
    }
    for (int k = 0; k < 7 && bad_column < 0; ++k) {
      char* end = nullptr;
      const std::string& cell = cells[k];
      v[k] = std::strtod(cell.c_str(), &end);
      while (end && (*end == ' ' || *end == '\t')) ++end;
      if (end == cell.c_str() || (end && *end != '\0') || !std::isfinite(v[k])) bad_column = k;
    }
    if (bad_column >= 0) {
      if (header_allowed && samples.empty()) {
        header_allowed = false;
        continue;
      }
      static const char* names[] = {"t_s", "ax", "ay", "az", "wx", "wy", "wz"};
      throw InputError(fmt::format("{}:{}: column {} ({}): expected a finite number, found '{}'", path, line_no,
                                   bad_column + 1, names[bad_column], cells[bad_column]));
    }
    header_allowed = false;
    dynamics::BaseSample s;
    s.t_s = v[0];
    s.f_B_mps2 = {v[1], v[2], v[3]};
    s.w_B_radps = {v[4], v[5], v[6]};
    // Past 1000 g, or 100 rad/s (16 turns a second), no rocket flies: a unit slip (mm/s^2,
    // deg/s) or a corrupt row.
    if (s.f_B_mps2.norm() > units::gee_to_mps2(1000.0)) {
      throw InputError(fmt::format("{}:{}: columns 2-4 (ax, ay, az): |f| = {:.4g} m/s^2 is past 1000 g: they are in m/s^2",
                                   path, line_no, s.f_B_mps2.norm()));
    }
    if (s.w_B_radps.norm() > 100.0) {
      throw InputError(fmt::format("{}:{}: columns 5-7 (wx, wy, wz): |w| = {:.4g} rad/s is past 100 rad/s: they are in rad/s, "
                                   "not deg/s",
                                   path, line_no, s.w_B_radps.norm()));
    }
    if (!samples.empty() && s.t_s < samples.back().t_s) {
      throw InputError(fmt::format("{}:{}: column 1 (t_s): time {} s goes back from {} s", path, line_no, s.t_s,
                                   samples.back().t_s));
    }
    if (!samples.empty() && s.t_s == samples.back().t_s) samples.back() = s;  // a repeated time: the last row holds
    else samples.push_back(s);
  }
  if (samples.size() < 2) throw InputError(fmt::format("{}: expected at least two samples, found {}", path, samples.size()));
  return std::make_shared<const dynamics::BaseMotion>(dynamics::BaseMotion::from_samples(std::move(samples), path));
}

}  // namespace stewie::studies
