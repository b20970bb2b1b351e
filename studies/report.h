#pragma once
// Writes a study's results: report.json (the contract other tools read), report.md and
// report.html (for a person; studies/report_html.cpp), joints.csv and servos.csv. Everything lands in DIR/<study>/ at once: files are
// written into a temporary directory that is renamed into place, so a reader never sees a
// partial report.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "loads/quasi_static.h"
#include "studies/study_file.h"

namespace stewie::studies {

/// What one case produced, by its type.
using CaseOutcome = std::variant<loads::CaseResult, loads::ClearanceSweepResult>;
bool outcome_pass(const CaseOutcome& c);

struct StudyReport {
  Study study;
  std::string robot_name;
  double moving_mass_kg = 0.0;
  dynamics::Topology topology;
  std::vector<CaseOutcome> cases;
  double elapsed_s = 0.0;
};

/// Helpers both human-readable reports use.
/// The cases of each type, in study order.
struct SplitCases {
  std::vector<const loads::CaseResult*> quasi_static;
  std::vector<const loads::ClearanceSweepResult*> clearance;
  int failed = 0;
};
SplitCases split_cases(const StudyReport& report);
/// The servo with the smallest margin and the joint with the largest force (case must be ok).
const loads::ServoMargin& weakest_servo(const loads::CaseResult& c);
const dynamics::JointReaction& most_loaded_joint(const loads::CaseResult& c);
/// "+0.25", or "inf" when nothing is applied.
std::string format_margin(double margin);

/// The report.json document ("stewie-report/1"). All vectors in the base frame, SI units.
nlohmann::json report_json(const StudyReport& report);

/// The human-readable report.md.
std::string report_markdown(const StudyReport& report);

/// Writes DIR/<study>/{report.json, report.md, report.html, joints.csv, servos.csv} atomically and returns
/// the directory. Throws std::runtime_error when the directory cannot be written.
std::string write_report(const StudyReport& report, const std::string& out_dir);

}  // namespace stewie::studies
