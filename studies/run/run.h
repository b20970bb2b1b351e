#pragma once
// Runs a study end to end: study file -> robot file -> model -> every case -> report.

#include <cstdio>
#include <string>
#include <vector>

#include "studies/input/config.h"
#include "studies/report/report.h"

namespace stewie::loads {
class Collective;
}

namespace stewie::studies {



/// How a study is run (the `run` command's options).
struct RunOptions {
  /// Where the report goes: its destination is checked (check_report_destination) before any
  /// case runs. Empty: not checked (the caller writes nowhere, or checks itself).
  std::string out_dir;
  /// Run cases past the size limits below anyway (`--force`).
  bool force = false;
  /// A case whose grid has more evaluations than this is refused before it runs (`--max-cases`).
  double max_cases = 1e10;
  /// A case that would hold more memory than this is refused; 0: the machine's physical memory.
  double max_memory_bytes = 0.0;
  /// Away from a terminal, a case logs its progress every 10 % once it has run this long
  /// (`--progress-after`); shorter cases stay one line each.
  double progress_after_s = 2.0;
};

/// The limits a study's cases must fit in before any of them runs: each case's estimate
/// (Analysis::estimate) against `options`. Returns a line per large case for the log; throws
/// InputError listing every case past a limit, with its estimate, unless options.force.
std::vector<std::string> check_sizes(const Study& study, const dynamics::Plant& plant, const RunOptions& options);

/// Loads the study and its robot, evaluates every case (printing one progress line per case
/// to `progress`, which may be null) and returns the results. Throws InputError for bad files.
///
/// With `processes` of more than one (an MPI job: docs/distributed.md) every process calls it
/// alike: envelopes are split over all of them, the other cases dealt round-robin, and the
/// results merged on rank 0, whose report is the one a single process makes (timings apart).
/// The other ranks return a report without cases and write nothing. A bad file on any process
/// throws AgreedInputError on every one.
///
/// Before any case runs: the report's destination is checked when options.out_dir is set (a
/// destination that must not be replaced is an InputError, not a lost run), and every case's
/// size against the options' limits (check_sizes).
///
/// A stop asked for by a signal (loads::request_stop) ends the run at the next case boundary
/// or progress report by throwing loads::Interrupted.
StudyReport run_study(const std::string& study_path, std::FILE* progress, loads::Collective* processes = nullptr,
                      const RunOptions& options = {});

/// Bad input that every process of a distributed run agreed on before any case ran (the
/// lowest rank's message): rank 0 prints it, every process exits 2.
class AgreedInputError : public InputError {
 public:
  explicit AgreedInputError(const std::string& what) : InputError(what) {}
};

}  // namespace stewie::studies
