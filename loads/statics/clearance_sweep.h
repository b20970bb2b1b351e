#pragma once
// Clearance over the workspace: the smallest distance between any two parts that should not
// touch, over a grid of plate poses. An interference (or a clearance below the allowable)
// fails the case.

#include <memory>
#include <string>
#include <vector>

#include "dynamics/kinematics.h"
#include "geometry/clearance.h"
#include "loads/analysis.h"
#include "loads/grid.h"

namespace stewie::loads {

struct ClearanceSweepCase {
  std::string name;
  Range roll_rad, pitch_rad, heave_m;
  double allowable_m = 0.0;  ///< the smallest clearance that passes (0: only interference fails)
};

/// Its results are shipped between processes with the fields STEWIE_OUTCOME_FIELDS lists in its .cpp: a field added here
/// is added there too.
struct ClearanceOutcome final : Outcome {
  void save_results(ArchiveWriter& a) const override;
  void load_results(ArchiveReader& a) override;
  ClearanceSweepCase input;
  int poses_checked = 0;
  int poses_unreachable = 0;  ///< grid points beyond the workspace or the servo travel (skipped)
  int pairs = 0;              ///< part pairs checked at every pose
  double min_clearance_m = 0.0;
  std::string part_a, part_b;  ///< the closest pair, e.g. "leg1.rod.link2", "plate.top_plate"
  dynamics::Configuration worst;  ///< the pose where it occurs
  Eigen::Vector3d worst_rpy_rad = Eigen::Vector3d::Zero();
  double worst_heave_m = 0.0;
  Eigen::Vector3d point_B = Eigen::Vector3d::Zero();  ///< where, in the base frame
  bool interference = false;
  /// min_clearance / allowable - 1 (allowable > 0); else -1 on interference, infinite without.
  double margin = 0.0;
};

/// The robot's part meshes and the pairs to check, built once; sweeps reuse them.
class ClearanceChecker {
 public:
  /// Sample spacing along edges: the reported clearance exceeds the true one by at most half.
  static constexpr double kSampleSpacing_m = 0.5e-3;

  explicit ClearanceChecker(const dynamics::Kinematics& kinematics);
  ~ClearanceChecker();

  /// Never throws for the case's own problems: they come back as Verdict::kError. Reports to
  /// `progress` after each roll step (which may throw Interrupted).
  ClearanceOutcome sweep(const ClearanceSweepCase& c, Progress* progress = nullptr) const;

 private:
  struct Instance;
  struct Pair;
  const dynamics::Kinematics& kin_;
  std::unique_ptr<geometry::ClearanceModel> model_;
  std::vector<Instance> instances_;
  std::vector<Pair> pairs_;
};

/// Grid poses a second that a clearance sweep of the reference robot checks on one core (it
/// runs on one): 405 poses (155 reachable) in 0.82 s with the part meshes built, measured with
/// `stewie run` while other builds shared the machine; rounded down.
inline constexpr double kClearancePosesPerSecond = 300.0;

class ClearanceSweepAnalysis final : public Analysis {
 public:
  /// The `type:` of its cases in a study, in its outcomes and in report.json.
  static constexpr const char* kType = "clearance_sweep";
  explicit ClearanceSweepAnalysis(ClearanceSweepCase c) : case_(std::move(c)) {}
  const std::string& name() const override { return case_.name; }
  const char* type() const override { return kType; }
  std::unique_ptr<Outcome> blank_outcome(const RunContext&) const override {
    return make_blank_outcome<ClearanceOutcome>(case_, type());
  }
  std::unique_ptr<Outcome> run(const RunContext& context) const override {
    return std::make_unique<ClearanceOutcome>(context.clearance().sweep(case_, &context.progress()));
  }
  /// Poses of the grid, at the rate tests/benchmarks measured (kClearancePosesPerSecond).
  std::optional<SizeEstimate> estimate(const dynamics::Plant&, int threads) const override;

 private:
  ClearanceSweepCase case_;
};

}  // namespace stewie::loads
