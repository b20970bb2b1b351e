#include "studies/run.h"

#include <chrono>
#include <fmt/format.h>
#include <unistd.h>

#include "dynamics/plant.h"
#include "studies/config.h"
#include "studies/robot_file.h"

namespace stewie::studies {
namespace {
// A progress bar for long cases, redrawn in place, on a terminal only (a log gets one line
// per case and nothing in between).
class TerminalProgress final : public loads::Progress {
 public:
  TerminalProgress(std::FILE* out, std::string label) : out_(out), label_(std::move(label)), tty_(out && isatty(fileno(out))) {}
  void update(double fraction) override {
    if (!tty_) return;
    const int percent = static_cast<int>(fraction * 100.0);
    if (percent == last_) return;
    last_ = percent;
    const int filled = percent / 5;
    fmt::print(out_, "\r{} [{:<20}] {:3d}%", label_, std::string(filled, '#'), percent);
    std::fflush(out_);
    drawn_ = true;
  }
  void clear() {
    if (drawn_) fmt::print(out_, "\r{:<{}}\r", "", label_.size() + 28);
  }

 private:
  std::FILE* out_;
  std::string label_;
  bool tty_;
  bool drawn_ = false;
  int last_ = -1;
};
// Forwards to the bar of the case being run (one context serves the whole study, so what it
// builds on first use is built once).
class CurrentProgress final : public loads::Progress {
 public:
  loads::Progress* target = nullptr;
  void update(double fraction) override {
    if (target) target->update(fraction);
  }
};
}  // namespace

StudyReport run_study(const std::string& study_path, std::FILE* progress) {
  const auto t0 = std::chrono::steady_clock::now();
  StudyReport report;
  report.study = load_study(study_path);
  const dynamics::Robot robot = load_robot(report.study.robot_path);
  std::shared_ptr<const dynamics::Plant> plant;
  try {
    plant = std::make_shared<const dynamics::Plant>(robot);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
  report.plant = plant;
  report.robot_name = robot.name;
  report.moving_mass_kg = dynamics::moving_mass_kg(robot);
  report.stall_torque_Nm = robot.servo.stall_torque_Nm;
  report.topology = plant->simbody().topology();

  const std::size_t n = report.study.cases.size();
  CurrentProgress current;
  const loads::RunContext context(*plant, &current);
  for (std::size_t i = 0; i < n; ++i) {
    const loads::Analysis& analysis = *report.study.cases[i];
    const std::string label = fmt::format("[{}/{}] {:<28}", i + 1, n, analysis.name());
    TerminalProgress bar(progress, label);
    current.target = &bar;
    const auto tc = std::chrono::steady_clock::now();
    std::unique_ptr<loads::Outcome> outcome = analysis.run(context);
    outcome->elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tc).count();
    bar.clear();
    current.target = nullptr;
    if (progress) {
      fmt::print(progress, "{} {:<5} {:.2f} ms  {}\n", label, loads::verdict_label(outcome->verdict),
                 outcome->elapsed_s * 1e3, outcome->headline);
    }
    report.cases.push_back(std::move(outcome));
  }
  report.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace stewie::studies
