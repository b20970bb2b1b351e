#include "studies/run.h"

#include <chrono>
#include <fmt/format.h>

#include "dynamics/model.h"
#include "studies/config.h"
#include "studies/robot_file.h"

namespace stewie::studies {

StudyReport run_study(const std::string& study_path, std::FILE* progress) {
  const auto t0 = std::chrono::steady_clock::now();
  StudyReport report;
  report.study = load_study(study_path);
  const dynamics::Robot robot = load_robot(report.study.robot_path);
  std::unique_ptr<dynamics::Model> model;
  try {
    model = std::make_unique<dynamics::Model>(robot);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
  report.robot_name = robot.name;
  report.moving_mass_kg = dynamics::moving_mass_kg(robot);
  report.topology = model->topology();

  const std::size_t n = report.study.cases.size();
  std::unique_ptr<loads::ClearanceChecker> clearance;  // built on first use: meshes and trees
  for (std::size_t i = 0; i < n; ++i) {
    const CaseSpec& spec = report.study.cases[i];
    const auto tc = std::chrono::steady_clock::now();
    std::string error;
    if (const auto* qs = std::get_if<loads::QuasiStaticCase>(&spec)) {
      const loads::CaseResult r = loads::evaluate(*model, *qs);
      error = r.error;
      report.cases.push_back(r);
    } else {
      if (!clearance) clearance = std::make_unique<loads::ClearanceChecker>(model->kinematics());
      const loads::ClearanceSweepResult r = clearance->sweep(std::get<loads::ClearanceSweepCase>(spec));
      error = r.ok ? fmt::format("min clearance {:.3f} mm ({} / {}) over {} poses", r.min_clearance_m * 1e3, r.part_a,
                                 r.part_b, r.poses_checked)
                   : r.error;
      report.cases.push_back(r);
    }
    if (progress) {
      const char* status = std::visit([](const auto& r) { return !r.ok ? "ERROR" : r.pass ? "pass" : "FAIL"; },
                                      report.cases.back());
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - tc).count();
      fmt::print(progress, "[{}/{}] {:<28} {:<5} {:.2f} ms{}\n", i + 1, n, case_name(spec), status, ms,
                 error.empty() ? "" : "  " + error);
    }
  }
  report.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace stewie::studies
