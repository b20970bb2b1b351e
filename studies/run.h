#pragma once
// Runs a study end to end: study file -> robot file -> model -> every case -> report.

#include <cstdio>
#include <string>

#include "studies/report.h"

namespace stewie::studies {

/// Loads the study and its robot, evaluates every case (printing one progress line per case
/// to `progress`, which may be null) and returns the results. Throws InputError for bad files.
StudyReport run_study(const std::string& study_path, std::FILE* progress);

}  // namespace stewie::studies
