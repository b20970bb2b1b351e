#pragma once
// Formatting shared by the report writers and the case kinds' renderers.

#include <Eigen/Core>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

namespace stewie::studies {

inline nlohmann::json json_vec(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }
/// Non-finite numbers (an infinite margin: nothing applied) have no JSON form: null.
inline nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

/// "+0.25", or "inf" when nothing is applied.
std::string format_margin(double margin);
/// A margin for an HTML table cell: negative ones are highlighted.
std::string html_margin(double margin);
/// The same for Markdown: negative ones in bold.
std::string md_margin(double margin);
/// "[1, 0, -12]" for a load factor, "[0.1, 2.3, 4.0] mm" and the like.
std::string format_vec(const Eigen::Vector3d& v, const char* spec = "{:g}");

}  // namespace stewie::studies
