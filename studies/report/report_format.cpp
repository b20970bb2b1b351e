#include "studies/report/report_format.h"

#include <fmt/format.h>

#include <algorithm>

namespace stewie::studies {

std::string format_margin(double m) { return std::isfinite(m) ? fmt::format("{:+.2f}", m) : "inf"; }
doc::Text margin_text(double m) { return m < 0 ? doc::alert(format_margin(m)) : doc::Text(format_margin(m)); }
std::string format_vec(const Eigen::Vector3d& v, const char* spec) {
  return "[" + fmt::format(fmt::runtime(spec), v.x()) + ", " + fmt::format(fmt::runtime(spec), v.y()) + ", " +
         fmt::format(fmt::runtime(spec), v.z()) + "]";
}

doc::Text verdict_text(bool pass) { return pass ? doc::pass("pass") : doc::fail("FAIL"); }

doc::Row error_row(std::vector<doc::Cell> first, const std::string& error, std::size_t columns) {
  const int across = static_cast<int>(columns) - static_cast<int>(first.size()) - 1;
  first.emplace_back(doc::Text(error), std::max(across, 1));
  first.emplace_back(doc::error("ERROR"));
  return {std::move(first), false};
}

doc::Text error_text(const std::string& error) { return doc::error("Error:") + " " + error; }

}  // namespace stewie::studies
