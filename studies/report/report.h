#pragma once
// Writes a study's results: report.json (the contract other tools read), report.md and
// report.html (for a person), and the CSV files the case kinds add (joints.csv, servos.csv,
// one <case>.csv per transient). Everything lands in DIR/<study>/ at once: files are written
// into a temporary directory that is renamed into place, so a reader never sees a partial
// report.

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "dynamics/plant.h"
#include "studies/input/study_file.h"

namespace stewie::studies {

struct StudyReport {
  Study study;
  /// The plant the cases ran on: outcomes point into its robot (for drawings), so it lives as
  /// long as the report.
  std::shared_ptr<const dynamics::Plant> plant;
  std::string robot_name;
  double moving_mass_kg = 0.0;
  double stall_torque_Nm = 0.0;
  dynamics::Topology topology;
  std::vector<std::unique_ptr<loads::Outcome>> cases;
  double elapsed_s = 0.0;

  struct Counts {
    int pass = 0, fail = 0, error = 0;
  };
  Counts counts() const;
  /// "PASS (12 pass, 0 fail, 0 error)" or "FAIL (9 pass, 2 fail, 1 error)".
  std::string verdict_line() const;
};

/// The study's sizing answers: the worst over its cases (loads::Sizing).
struct StudySizing {
  double servo_torque_needed_Nm = 0.0;
  std::string servo_case;
  std::optional<double> max_payload_kg;  ///< empty: some case fails with no payload
  std::string payload_case;
  std::string limited_by;
  std::string text(double stall_Nm) const;
};
std::optional<StudySizing> study_sizing(const StudyReport& report);

/// The report.json document ("stewie-report/1"). All vectors in the base frame, SI units.
nlohmann::json report_json(const StudyReport& report);

/// The human-readable report.md.
std::string report_markdown(const StudyReport& report);

/// report.html: the same for a browser, with plots (inline SVG: opens offline).
std::string report_html(const StudyReport& report);

/// The file that marks a folder as a report stewie wrote: DIR/<study>/.stewie-report. Only a
/// folder that holds it (or, from before it existed, a report.json of schema stewie-report/1)
/// is ever replaced.
inline constexpr const char* kReportMarker = ".stewie-report";

/// Checks, before any case runs, that DIR/<study>/ may be written: DIR is a folder or absent,
/// and DIR/<study> is absent or a report folder that stewie wrote. Never a symbolic link, a
/// file, or a folder of the user's. Throws InputError saying what is there and what to do.
void check_report_destination(const std::string& out_dir, const std::string& study_name);

/// Writes DIR/<study>/ atomically and returns the directory. The previous report there, if
/// any, is replaced only when check_report_destination() passes (checked again under the
/// writers' lock). Throws InputError for a destination it must not replace, std::runtime_error
/// when the directory cannot be written.
std::string write_report(const StudyReport& report, const std::string& out_dir);

}  // namespace stewie::studies
