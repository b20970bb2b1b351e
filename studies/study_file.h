#pragma once
// Reads a study file: which robot, and the load cases to run on it.

#include <string>
#include <variant>
#include <vector>

#include "loads/clearance_sweep.h"
#include "loads/quasi_static.h"

namespace stewie::studies {

/// One case of a study, by its `type:`.
using CaseSpec = std::variant<loads::QuasiStaticCase, loads::ClearanceSweepCase>;
const std::string& case_name(const CaseSpec& c);

struct Study {
  std::string name;        ///< `study:` key, else the file's stem
  std::string file;
  std::string description;
  std::string robot_path;  ///< resolved: "stewie" or a path relative to the study file
  std::vector<CaseSpec> cases;
};

/// Default factor of safety when neither the case nor the study sets one: 1.5, the usual
/// ultimate factor for flight hardware (NASA-STD-5001B, metallic structures) and the one the
/// paper uses.
inline constexpr double kDefaultFactorOfSafety = 1.5;

/// Parses and checks a study file. Throws InputError naming the file, key path and line.
Study load_study(const std::string& path);

}  // namespace stewie::studies
