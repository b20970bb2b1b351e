#pragma once
// Reads a study file: which robot, and the cases to run on it (each read by its CaseKind).

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "loads/analysis.h"

namespace stewie::studies {

class CaseKind;

struct Study {
  std::string name;        ///< `study:` key, else the file's stem
  std::string file;
  std::string description;
  std::string robot_path;  ///< resolved: "stewie" or a path relative to the study file
  std::vector<std::unique_ptr<loads::Analysis>> cases;
  /// kinds[i] is the kind cases[i] was read by: the runner and the report render each case
  /// through it, never looking its type up by string.
  std::vector<const CaseKind*> kinds;
  /// Values that run but look wrong ("file:line:col: key.path: why"), from the study file and
  /// its robot's: in report.json `warnings`, report.md and report.html, and the run's log.
  std::vector<std::string> warnings;
};

/// Default factor of safety when neither the case nor the study sets one: 1.5, the usual
/// ultimate factor for flight hardware (NASA-STD-5001B, metallic structures) and the one the
/// paper uses.
inline constexpr double kDefaultFactorOfSafety = 1.5;

/// Longest study or case name: it names a folder and files, with room for the temporary
/// names stewie derives from it within the file system's 255 bytes.
inline constexpr std::size_t kMaxNameLength = 100;

/// Why `name` cannot name a study's folder or a case's files, or empty when it can. A name is
/// one path component of letters, digits, '-', '_' and '.', starting with a letter or digit,
/// at most kMaxNameLength long: so never "", ".", "..", an absolute path, a path with '/' or
/// '\\', control bytes or markup.
std::string name_problem(const std::string& name);

struct MapSpec;
/// The study file's top-level schema (each case type's is its CaseKind's).
std::vector<const MapSpec*> study_file_schema();

/// The reference study, studies/examples/altair-loads.yaml.
std::string reference_study_path();

/// Parses and checks a study file. Throws InputError naming the file, key path and line.
Study load_study(const std::string& path);

}  // namespace stewie::studies
