#include "studies/run/run.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <thread>
#include <unistd.h>

#include "dynamics/plant.h"
#include "geometry/units.h"
#include "loads/outcome_archive.h"
#include "studies/run/mpi_world.h"
#include "studies/input/config.h"
#include "studies/input/robot_file.h"

namespace stewie::studies {
namespace {
// Progress of a long case, with the time it has left. On a terminal: a bar redrawn in place.
// Elsewhere (a log, CI): a line at every 10 %, once the case has run for 2 s, so short cases
// stay one line each.
class TerminalProgress final : public loads::Progress {
 public:
  TerminalProgress(std::FILE* out, std::string label, double quiet_s)
      : out_(out),
        label_(std::move(label)),
        tty_(out && isatty(fileno(out))),
        quiet_s_(quiet_s),
        start_(std::chrono::steady_clock::now()) {}
  void update(double fraction) override {
    if (!out_) return;
    const int percent = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * 100.0);
    if (percent == last_) return;
    last_ = percent;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const std::string eta = fraction > 0.01 ? fmt::format("ETA {}", eta_text(elapsed * (1.0 - fraction) / fraction)) : "";
    if (tty_) {
      const std::string line = fmt::format("\r{} [{:<20}] {:3d}%  {:<14}", label_, std::string(percent / 5, '#'), percent, eta);
      fmt::print(out_, "{}", line);
      std::fflush(out_);
      width_ = line.size();
    } else if (elapsed >= quiet_s_ && percent / 10 > logged_ / 10 && percent < 100) {
      logged_ = percent;
      fmt::print(out_, "{} {:3d}%  {}\n", label_, percent / 10 * 10, eta);
      std::fflush(out_);
    }
  }
  void clear() {
    if (width_ > 0) fmt::print(out_, "\r{:<{}}\r", "", width_);
  }

 private:
  static std::string eta_text(double s) {
    if (s >= 3600) return fmt::format("{:.0f} h {:02.0f} min", std::floor(s / 3600), std::fmod(s, 3600) / 60);
    if (s >= 60) return fmt::format("{:.0f} min {:02.0f} s", std::floor(s / 60), std::fmod(s, 60));
    return fmt::format("{:.0f} s", s);
  }
  std::FILE* out_;
  std::string label_;
  bool tty_;
  double quiet_s_;
  std::chrono::steady_clock::time_point start_;
  std::size_t width_ = 0;
  int last_ = -1, logged_ = 0;
};
// Forwards to the bar of the case being run (one context serves the whole study, so what it
// builds on first use is built once).
// A stop asked for by a signal ends the case here, inside its loop (loads::Interrupted).
class CurrentProgress final : public loads::Progress {
 public:
  loads::Progress* target = nullptr;
  void update(double fraction) override {
    loads::throw_if_stopped();
    if (target) target->update(fraction);
  }
};

std::string bytes_text(double b) {
  if (b >= 1e9) return fmt::format("{:.1f} GB", b / 1e9);
  if (b >= 1e6) return fmt::format("{:.0f} MB", b / 1e6);
  return fmt::format("{:.0f} kB", b / 1e3);
}
std::string seconds_text(double s) {
  if (s >= 86400 * 365.0) return fmt::format("{:.2g} years", s / (86400 * 365.0));
  if (s >= 86400) return fmt::format("{:.1f} days", s / 86400);
  if (s >= 3600) return fmt::format("{:.1f} h", s / 3600);
  if (s >= 60) return fmt::format("{:.1f} min", s / 60);
  return fmt::format("{:.1f} s", s);
}
std::string estimate_text(const loads::SizeEstimate& e) {
  std::string t = fmt::format("{:.3g} evaluations ({}), about {} ({}), {} of memory", e.cases, e.grid,
                              seconds_text(e.seconds), e.rate, bytes_text(e.memory_bytes));
  if (e.disk_bytes > 0) t += fmt::format(", {} written", bytes_text(e.disk_bytes));
  return t;
}
double physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
}

// Loads the study and its robot and builds the plant. Throws InputError.
std::shared_ptr<const dynamics::Plant> load_all(const std::string& study_path, const RunOptions& options, StudyReport& report,
                                                dynamics::Robot& robot, std::FILE* progress) {
  report.study = load_study(study_path);
  if (!options.out_dir.empty()) check_report_destination(options.out_dir, report.study.name);
  robot = load_robot(report.study.robot_path);
  std::shared_ptr<const dynamics::Plant> plant;
  try {
    plant = std::make_shared<const dynamics::Plant>(robot);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
  for (const std::string& line : check_sizes(report.study, *plant, options)) {
    if (progress) fmt::print(progress, "{}\n", line);
  }
  return plant;
}

// Runs one case, timed, with a bar while it runs (on a terminal) and its line after. With
// `split`, a case that splits itself runs its share on this process (Analysis::run_split), and
// the outcome is null on every rank but 0.
std::unique_ptr<loads::Outcome> run_case(const loads::Analysis& analysis, const loads::RunContext& context,
                                         CurrentProgress& current, std::FILE* progress, const std::string& label,
                                         double quiet_s, const std::string& prefix = "", loads::Collective* split = nullptr) {
  TerminalProgress bar(prefix.empty() ? progress : nullptr, label, quiet_s);
  current.target = &bar;
  const auto tc = std::chrono::steady_clock::now();
  std::unique_ptr<loads::Outcome> outcome = split ? analysis.run_split(context, *split) : analysis.run(context);
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tc).count();
  bar.clear();
  current.target = nullptr;
  if (!outcome) return outcome;
  outcome->elapsed_s = elapsed_s;
  if (progress) {
    fmt::print(progress, "{}{} {:<5} {:.2f} ms  {}{}\n", prefix, label, loads::verdict_label(outcome->verdict),
               units::s_to_ms(outcome->elapsed_s), outcome->headline,
               split ? fmt::format(" (over {} ranks)", split->size()) : "");
  }
  return outcome;
}

// ---- Several processes (docs/distributed.md) -------------------------------------------

// The runner's message tag (below loads::kFirstCaseTag): each process's results for rank 0.
constexpr int kTagResults = 3;

void put_u64(std::string& out, std::uint64_t v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); }
std::uint64_t get_u64(const std::string& in, std::size_t& at) {
  std::uint64_t v = 0;
  if (in.size() - at < sizeof v) throw std::runtime_error("distributed results: a truncated message");
  std::memcpy(&v, in.data() + at, sizeof v);
  at += sizeof v;
  return v;
}

// Every case over every process: envelopes split over all of them, the other cases dealt
// round-robin in study order (the k-th non-envelope case to rank k mod N). Every process walks
// the cases in the same order, so the envelopes' collective steps meet. Rank 0 gets every
// outcome: its own, the envelopes', and the others' loaded into blank outcomes of its own
// study. An unexpected exception in a case becomes that case's ERROR outcome here (one process
// must not leave the others waiting for results it will never send).
std::vector<std::unique_ptr<loads::Outcome>> run_everywhere(const Study& study, const loads::RunContext& context,
                                                           CurrentProgress& current, std::FILE* progress,
                                                           loads::Collective& processes, double quiet_s) {
  const int rank = processes.rank(), size = processes.size();
  const std::size_t n = study.cases.size();
  const std::string prefix = rank == 0 ? "" : fmt::format("rank {}: ", rank);
  std::vector<std::unique_ptr<loads::Outcome>> outcomes(n);
  std::string results;  // (case index, its archive) of the cases this rank ran, for rank 0
  std::size_t dealt = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const loads::Analysis& analysis = *study.cases[i];
    const std::string label = fmt::format("[{}/{}] {:<28}", i + 1, n, analysis.name());
    if (analysis.splits()) {  // every process runs its share; rank 0 gets the outcome
      std::unique_ptr<loads::Outcome> o =
          run_case(analysis, context, current, rank == 0 ? progress : nullptr, label, quiet_s, "", &processes);
      if (rank == 0) outcomes[i] = std::move(o);
      continue;
    }
    if (static_cast<int>(dealt++ % size) != rank) continue;
    std::unique_ptr<loads::Outcome> o;
    try {
      o = run_case(analysis, context, current, progress, label, quiet_s, prefix);
    } catch (const std::exception& e) {
      o = analysis.blank_outcome(context);
      if (!o) throw;
      o->verdict = loads::Verdict::kError;
      o->error = fmt::format("case '{}': {}", analysis.name(), e.what());
      o->headline = o->error;
      current.target = nullptr;
    }
    if (rank == 0) {
      outcomes[i] = std::move(o);
    } else {
      const std::string bytes = loads::save_outcome(*o);
      put_u64(results, i);
      put_u64(results, bytes.size());
      results += bytes;
    }
  }
  if (rank != 0) {
    processes.send(0, kTagResults, results);
    return {};
  }
  for (int r = 1; r < size; ++r) {
    const std::string msg = processes.receive(r, kTagResults);
    for (std::size_t at = 0; at < msg.size();) {
      const std::size_t i = get_u64(msg, at), len = get_u64(msg, at);
      if (i >= n || msg.size() - at < len) throw std::runtime_error("distributed results: a malformed message");
      std::unique_ptr<loads::Outcome> o = study.cases[i]->blank_outcome(context);
      if (!o) {
        throw std::runtime_error(fmt::format("case '{}': its type '{}' cannot be shipped between processes (no blank_outcome)",
                                             study.cases[i]->name(), study.cases[i]->type()));
      }
      loads::load_outcome(std::string_view(msg).substr(at, len), *o);
      at += len;
      outcomes[i] = std::move(o);
    }
  }
  return outcomes;
}
}  // namespace

std::vector<std::string> check_sizes(const Study& study, const dynamics::Plant& plant, const RunOptions& options) {
  const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const double memory_limit = options.max_memory_bytes > 0 ? options.max_memory_bytes : physical_memory_bytes();
  std::vector<std::string> lines, refused;
  for (const auto& c : study.cases) {
    const std::optional<loads::SizeEstimate> e = c->estimate(plant, threads);
    if (!e) continue;
    const std::string text = fmt::format("case '{}' ({}): {}", c->name(), c->type(), estimate_text(*e));
    std::string past;
    if (e->cases > options.max_cases) past = fmt::format("more than {:.3g} evaluations", options.max_cases);
    if (memory_limit > 0 && e->memory_bytes > memory_limit) {
      past += fmt::format("{}more memory than the {} this machine has", past.empty() ? "" : " and ", bytes_text(memory_limit));
    }
    if (!past.empty()) refused.push_back(text + ": " + past);
    else if (e->seconds > 10.0 || e->memory_bytes > 1e9 || e->disk_bytes > 0) lines.push_back("size of " + text);
  }
  if (!refused.empty() && !options.force) {
    std::string msg = fmt::format("{}: refused before running, too large:", study.file);
    for (const auto& r : refused) msg += "\n  " + r;
    throw InputError(msg + "\nMake the grid coarser, or run it anyway with --force");
  }
  for (const auto& r : refused) lines.push_back("size of " + r + " (--force: running it anyway)");
  return lines;
}

StudyReport run_study(const std::string& study_path, std::FILE* progress, loads::Collective* processes, const RunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  StudyReport report;
  dynamics::Robot robot;
  std::shared_ptr<const dynamics::Plant> plant;
  if (processes && processes->size() > 1) {
    // Every process reads the same files; they agree before any case runs, so that a bad file
    // (or one missing on some machine, or a robot's CAD that cannot be read) stops all of
    // them, its message printed once.
    std::string why;
    try {
      RunOptions mine = options;
      if (processes->rank() != 0) mine.out_dir.clear();  // only rank 0 writes
      plant = load_all(study_path, mine, report, robot, processes->rank() == 0 ? progress : nullptr);
    } catch (const std::exception& e) {
      why = e.what();
      if (why.empty()) why = "the study could not be loaded";
    }
    for (const std::string& w : processes->all_gather(why)) {
      if (!w.empty()) throw AgreedInputError(w);
    }
  } else {
    plant = load_all(study_path, options, report, robot, progress);
  }
  report.plant = plant;
  report.robot_name = robot.name;
  report.study.warnings.insert(report.study.warnings.end(), robot.warnings.begin(), robot.warnings.end());
  if (progress && (!processes || processes->rank() == 0)) {
    for (const std::string& w : report.study.warnings) fmt::print(progress, "warning: {}\n", w);
  }
  report.moving_mass_kg = dynamics::moving_mass_kg(robot);
  report.stall_torque_Nm = robot.servo.stall_torque_Nm;
  report.topology = plant->simbody().topology();

  const std::size_t n = report.study.cases.size();
  CurrentProgress current;
  const loads::RunContext context(*plant, &current);
  if (processes && processes->size() > 1) {
    report.cases = run_everywhere(report.study, context, current, progress, *processes, options.progress_after_s);
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      const loads::Analysis& analysis = *report.study.cases[i];
      const std::string label = fmt::format("[{}/{}] {:<28}", i + 1, n, analysis.name());
      try {
        loads::throw_if_stopped();  // a case boundary
        report.cases.push_back(run_case(analysis, context, current, progress, label, options.progress_after_s));
      } catch (loads::Interrupted& stop) {
        stop.case_name = analysis.name();
        throw;
      }
    }
  }
  report.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace stewie::studies
