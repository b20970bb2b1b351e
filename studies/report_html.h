#pragma once
// report.html: the study for a person, with plots drawn as inline SVG (opens offline, no
// scripts). Written beside report.json by write_report().

#include <string>

#include "studies/report.h"

namespace stewie::studies {

std::string report_html(const StudyReport& report);

}  // namespace stewie::studies
