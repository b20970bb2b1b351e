#pragma once
// Formatting shared by the report writers and the case kinds' renderers.

#include <Eigen/Core>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "studies/report/document.h"

namespace stewie::studies {

inline nlohmann::json json_vec(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }
/// Non-finite numbers (an infinite margin: nothing applied) have no JSON form: null.
inline nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

/// "+0.25", or "inf" when nothing is applied.
std::string format_margin(double margin);
/// A margin in a report: negative ones stand out.
doc::Text margin_text(double margin);
/// "[1, 0, -12]" for a load factor, "[0.1, 2.3, 4.0] mm" and the like.
std::string format_vec(const Eigen::Vector3d& v, const char* spec = "{:g}");

/// A case's result: "pass" or "FAIL".
doc::Text verdict_text(bool pass);
/// The row of a summary table for a case that could not be evaluated: its first cells, the
/// error across the columns up to the last, and ERROR in the last.
doc::Row error_row(std::vector<doc::Cell> first, const std::string& error, std::size_t columns);
/// "Error: <why>", for a case's section.
doc::Text error_text(const std::string& error);

}  // namespace stewie::studies
