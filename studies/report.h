#pragma once
// Writes a study's results: report.json (the contract other tools read), report.md and
// report.html (for a person), and the CSV files the case kinds add (joints.csv, servos.csv,
// one <case>.csv per transient). Everything lands in DIR/<study>/ at once: files are written
// into a temporary directory that is renamed into place, so a reader never sees a partial
// report.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "studies/study_file.h"

namespace stewie::studies {

struct StudyReport {
  Study study;
  std::string robot_name;
  double moving_mass_kg = 0.0;
  dynamics::Topology topology;
  std::vector<std::unique_ptr<loads::Outcome>> cases;
  double elapsed_s = 0.0;

  struct Counts {
    int pass = 0, fail = 0, error = 0;
  };
  Counts counts() const;
  /// "PASS" or "FAIL (2 fail, 1 error of 12)".
  std::string verdict_line() const;
};

/// The report.json document ("stewie-report/1"). All vectors in the base frame, SI units.
nlohmann::json report_json(const StudyReport& report);

/// The human-readable report.md.
std::string report_markdown(const StudyReport& report);

/// report.html: the same for a browser, with plots (inline SVG: opens offline).
std::string report_html(const StudyReport& report);

/// Writes DIR/<study>/ atomically and returns the directory. Throws std::runtime_error when
/// the directory cannot be written.
std::string write_report(const StudyReport& report, const std::string& out_dir);

}  // namespace stewie::studies
