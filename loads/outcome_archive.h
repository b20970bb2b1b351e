#pragma once
// A binary archive of every Outcome's results, so that a case run in one process (an MPI
// rank, docs/distributed.md) can be rendered by another: save_outcome() in the process that ran
// it, load_outcome() into the blank outcome (Analysis::blank_outcome) of the same case in the
// process that writes the report. What an outcome holds of its study (its `input`, the robot
// pointer) is not shipped: the receiver has the same study loaded and the blank carries it.
//
// The common fields are written here; each kind's own by the outcome itself
// (Outcome::save_results, loads/archive.h), so this file knows no kind. A field added to an
// outcome is added to its STEWIE_OUTCOME_FIELDS too: the round-trip test
// (tests/studies/distributed_test.cpp) renders every kind from both and finds a forgotten one.

#include <stdexcept>
#include <string>
#include <string_view>

#include "loads/analysis.h"

namespace stewie::loads {

/// The results of `o` (every field but its input and pointers into the plant).
std::string save_outcome(const Outcome& o);
/// Loads what save_outcome() wrote into `into`, an outcome of the same type (a blank one).
/// Throws std::runtime_error when the bytes are not an outcome of that type.
void load_outcome(std::string_view bytes, Outcome& into);

}  // namespace stewie::loads
