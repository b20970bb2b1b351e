#pragma once
// The robustness suite's way of trying an input: run the stewie binary as a user would, in a
// private folder, with a time limit, and keep its exit code and everything it printed.

#include <string>
#include <vector>

namespace stewie::robustness {

struct Result {
  int exit_code = -1;      ///< the process's exit status; 128 + N when signal N ended it
  bool timed_out = false;  ///< killed at the time limit (a hang)
  std::string output;      ///< stdout and stderr, interleaved
};

/// Runs `stewie args...` with `dir` as its working directory, killed after `timeout_s`.
Result run_stewie(const std::vector<std::string>& args, const std::string& dir, double timeout_s = 60.0);

/// The same, sending `signal` to stewie once its output holds `ready` and `delay_s` more has
/// passed: a user's Ctrl-C, a scheduler's SIGTERM, or a SIGKILL.
Result run_stewie_and_signal(const std::vector<std::string>& args, const std::string& dir, int signal,
                             const std::string& ready, double delay_s, double timeout_s = 120.0);

/// A new empty folder under the build tree for one test (removed first if a previous run left it).
std::string fresh_dir(const std::string& test_name);

/// Writes `text` to `path` (creating parent folders).
void write_text(const std::string& path, const std::string& text);

/// Every path under `dir`, relative to it, sorted: a snapshot to compare before and after a run.
std::vector<std::string> tree(const std::string& dir);

/// A small study of the reference robot with one quasi-static case: `extra` is spliced in at
/// the top level (for example "study: x\n").
std::string small_study(const std::string& extra, const std::string& case_name = "pad");

}  // namespace stewie::robustness
