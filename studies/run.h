#pragma once
// Runs a study end to end: study file -> robot file -> model -> every case -> report.

#include <cstdio>
#include <string>

#include "studies/config.h"
#include "studies/report.h"

namespace stewie::studies {

class Communicator;

/// Loads the study and its robot, evaluates every case (printing one progress line per case
/// to `progress`, which may be null) and returns the results. Throws InputError for bad files.
///
/// With `processes` of more than one (an MPI job: docs/distributed.md) every process calls it
/// alike: envelopes are split over all of them, the other cases dealt round-robin, and the
/// results merged on rank 0, whose report is the one a single process makes (timings apart).
/// The other ranks return a report without cases and write nothing. A bad file on any process
/// throws AgreedInputError on every one.
///
/// With `out_dir` set, the report's destination DIR/<study>/ is checked (check_report_destination)
/// after the study is read and before any case runs, so a destination that must not be replaced
/// is an InputError, not a lost run.
StudyReport run_study(const std::string& study_path, std::FILE* progress, Communicator* processes = nullptr,
                      const std::string& out_dir = "");

/// Bad input that every process of a distributed run agreed on before any case ran (the
/// lowest rank's message): rank 0 prints it, every process exits 2.
class AgreedInputError : public InputError {
 public:
  explicit AgreedInputError(const std::string& what) : InputError(what) {}
};

}  // namespace stewie::studies
