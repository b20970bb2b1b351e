#pragma once
// Worst-case envelopes: over a grid of plate poses x load directions x load magnitudes x
// payload masses (of one payload body: a point at the plate point, or a centre of mass and an
// inertia), the worst torque of every servo, the worst force at every joint and the worst link
// stress, each with the case that produced it. Every case streams to a gzip CSV as it goes.
//
// The kernel (docs/envelope.md): at one pose and one payload the rigid statics is linear in the
// apparent gravity g, so three solves of the Eigen reaction kernel (dynamics/reactions.h) for
// g = e_x, e_y, e_z give every servo torque and joint reaction of every direction and magnitude
// as T g: superposition of a linear system, exact to round-off (the self-check holds it to
// Simbody's quasi-static answer). Link stress is not linear in g (absolute values, von Mises)
// but it is even, convex and positively homogeneous in it, which bounds it from the same three
// solves and lets a branch and bound find its exact worst with few evaluations.

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "loads/analysis.h"
#include "loads/archive.h"
#include "loads/grid.h"
#include "loads/statics/link_loads.h"

namespace stewie::loads {

struct EnvelopeCase {
  std::string name;
  Range roll_rad, pitch_rad, heave_m;        ///< the pose grid, roll slowest, heave fastest
  std::vector<Eigen::Vector3d> directions;   ///< unit directions of the load factor, base frame
  std::string directions_description;       ///< "200 (Fibonacci sphere)", "a list of 6"
  Range magnitude_g;                         ///< |load factor|, in g (min >= 0)
  std::vector<double> payloads_kg = {0.0};   ///< the payload masses of the grid
  /// The payload body the masses are of: its centre of mass p_PQ_P (plate frame, from the plate
  /// point) and its inertia I_Q_P at mass_kg; each mass of the grid keeps the centre of mass and
  /// scales the inertia in proportion (scaled_payload). Default: a point at the plate point.
  dynamics::Payload payload_body;
  double factor_of_safety = 1.5;             ///< servo margins: allowable / (factor x |torque|) - 1
  StrengthFactors strength;                  ///< link stress margins (only the yield factor is used)
  bool link_stress = true;                   ///< when the robot has link sections
  int self_check_samples = 20;               ///< cases re-solved with Simbody
  std::uint64_t seed = 1;                    ///< which cases the self-check samples
  bool write_csv = true;
  /// Where the rows stream. Empty: a temporary file that the outcome owns (and removes); the
  /// report copies it in as `<case>.csv.gz`.
  std::string csv_path;
  int threads = 0;  ///< TBB threads for this case; 0: every core

  /// The payload of grid payload `i`: payload_body at payloads_kg[i].
  dynamics::Payload payload(int i) const;
  int pose_count() const { return roll_rad.steps * pitch_rad.steps * heave_m.steps; }
  long long cases_per_pose() const {
    return static_cast<long long>(payloads_kg.size()) * static_cast<long long>(directions.size()) * magnitude_g.steps;
  }
  long long case_count() const { return cases_per_pose() * pose_count(); }
};

/// `count` directions spread evenly over the unit sphere: a Fibonacci (golden-angle) spiral
/// from +z to -z. Deterministic.
std::vector<Eigen::Vector3d> fibonacci_sphere(int count);

/// One case of the grid. Its index runs over the whole grid, skipped poses included:
/// ((pose x payloads + payload) x directions + direction) x magnitudes + magnitude, with
/// pose = (roll x pitch_steps + pitch) x heave_steps + heave. Ties between cases are broken by
/// the smaller index, so an answer never depends on the thread count.
struct EnvelopePoint {
  long long index = -1;
  int pose = 0, payload = 0, direction = 0, magnitude = 0;
  double roll_rad = 0.0, pitch_rad = 0.0, heave_m = 0.0;
  Eigen::Vector3d load_factor_g = Eigen::Vector3d::Zero();  ///< apparent gravity, in g
  double payload_kg = 0.0;
  Eigen::Vector3d gravity_B_mps2() const;
};
template <class A>
void io(A& a, EnvelopePoint& x) {
  fields(a, x.index, x.pose, x.payload, x.direction, x.magnitude, x.roll_rad, x.pitch_rad, x.heave_m, x.load_factor_g,
         x.payload_kg);
}

EnvelopePoint envelope_point(const EnvelopeCase& c, long long index);

struct EnvelopeServo {
  std::string name;        ///< "leg2"
  double torque_Nm = 0.0;  ///< the largest |torque| over the envelope, with its sign (the motor's)
  double margin = std::numeric_limits<double>::infinity();
  /// The output shaft's (gear train's) torque: quasi-static, so the motor's (the rotor does
  /// not accelerate), against the gear strength.
  double gear_torque_Nm = 0.0;
  double gear_margin = std::numeric_limits<double>::infinity();
  EnvelopePoint at;
};
template <class A>
void io(A& a, EnvelopeServo& x) { fields(a, x.name, x.torque_Nm, x.margin, x.at, x.gear_torque_Nm, x.gear_margin); }


struct EnvelopeJoint {
  std::string name;  ///< "leg1.ball"
  double force_N = 0.0;
  EnvelopePoint at;
};
template <class A>
void io(A& a, EnvelopeJoint& x) { fields(a, x.name, x.force_N, x.at); }


struct EnvelopeLink {
  std::string name;            ///< the link with the worst yield margin, "leg1.rod"
  double von_mises_Pa = 0.0;   ///< the largest von Mises stress over the links in that case
  double margin_yield = std::numeric_limits<double>::infinity();
  EnvelopePoint at;
  long long evaluations = 0;   ///< link_stress_summary calls the branch and bound made
  long long candidates = 0;    ///< the (pose, payload, direction) triples it had to cover
};
template <class A>
void io(A& a, EnvelopeLink& x) { fields(a, x.name, x.von_mises_Pa, x.margin_yield, x.at, x.evaluations, x.candidates); }


/// Cases re-solved with Simbody (evaluate()) against the kernel.
struct EnvelopeSelfCheck {
  int sampled = 0;
  /// max over the samples of max(|dtau| / max|tau|, |dF| / max|F|), servo torques and joint
  /// force vectors (scales floored at 1e-6 N m and 1e-3 N).
  double worst_relative_difference = 0.0;
  /// The link stress from the kernel's reactions against the one from Simbody's.
  double link_stress_relative_difference = 0.0;
  /// Samples whose link stress exceeded the bound the branch and bound prunes with (must be 0).
  int link_bound_violations = 0;
  std::string error;  ///< a sample Simbody could not evaluate
};
template <class A>
void io(A& a, EnvelopeSelfCheck& x) {
  fields(a, x.sampled, x.worst_relative_difference, x.link_stress_relative_difference, x.link_bound_violations, x.error);
}


/// Its results are shipped between processes with the fields STEWIE_OUTCOME_FIELDS lists in its .cpp: a field added here
/// is added there too.
struct EnvelopeOutcome final : Outcome {
  void save_results(ArchiveWriter& a) const override;
  void load_results(ArchiveReader& a) override;
  EnvelopeCase input;
  double allowable_torque_Nm = 0.0;  ///< what servo margins are against (ServoSpec::allowable_torque_Nm)
  long long cases_total = 0;      ///< the grid, skipped poses included
  long long cases_evaluated = 0;
  int poses_total = 0, poses_evaluated = 0, poses_skipped = 0;
  int skipped_beyond_travel = 0, skipped_unreachable = 0, skipped_singular = 0;
  std::array<EnvelopeServo, dynamics::kNumLegs> servos;
  std::array<EnvelopeJoint, dynamics::kNumJoints> joints;
  EnvelopeServo worst_servo;  ///< the smallest margin of the three
  EnvelopeJoint worst_joint;
  std::optional<EnvelopeLink> link;  ///< empty when the robot has no link sections (or off)
  EnvelopeSelfCheck self_check;
  /// Per pose (grid order): the smallest servo margin over every direction, magnitude and
  /// payload; NaN where the pose was skipped. The report's heat maps.
  std::vector<double> pose_margin;
  /// The same over magnitudes and payloads for the worst servo case's direction only.
  std::vector<double> pose_margin_worst_direction;
  double seconds = 0.0;  ///< the sweep (kernel, link stress, CSV); not the self-check
  double self_check_seconds = 0.0;
  int threads = 0;  ///< TBB threads (over several processes: their sum)
  std::string results_csv;   ///< the file name in the case's folder of the report: "results.csv.gz" (empty: none)
  std::string results_path;  ///< where the rows are now
  std::shared_ptr<const std::string> temporary_file;  ///< removes results_path when the last copy goes
  double cases_per_s() const { return seconds > 0.0 ? cases_evaluated / seconds : 0.0; }
};

/// Runs the envelope. Never throws for the case's own problems (nothing reachable, a CSV that
/// cannot be written): they come back as Verdict::kError. `progress` may be null.
/// It is start_envelope(), run_envelope_share() over the whole grid, then finish_envelope().
EnvelopeOutcome run_envelope(const dynamics::Plant& plant, const EnvelopeCase& c, Progress* progress = nullptr);

// ---- One envelope over several processes (docs/distributed.md) --------------------------

/// The largest value of a quantity over part of the grid and the case (grid index) that gave
/// it; equal values keep the smaller index, so shares merge in any order to the same answer.
struct EnvelopeBest {
  double value = -1.0;  ///< every candidate is >= 0, so the first one wins
  long long index = std::numeric_limits<long long>::max();
  double signed_value = 0.0;
};
template <class A>
void io(A& a, EnvelopeBest& x) { fields(a, x.value, x.index, x.signed_value); }


/// One process's share of the grid: the poses [first_pose, end_pose), a contiguous run of the
/// grid order, so that the shares' CSV rows, appended in share order, are the one file a
/// single process writes.
struct EnvelopeShare {
  int first_pose = 0, end_pose = 0;
  int threads = 0;          ///< TBB threads; 0: the case's `threads`
  bool csv_header = true;   ///< the first share writes the header row
  std::string csv_path;     ///< where this share's rows stream (gzip members); empty: no rows
  /// Between the two passes every share must prune the link stress search against the same
  /// incumbent (the best seed of the whole grid), so that the evaluations, and not only the
  /// answer, are those of one process. Given this share's best, returns the best of all (a
  /// collective call: every share makes it). Empty: this share is the whole grid.
  std::function<EnvelopeBest(const EnvelopeBest&)> best_of_all;
};

/// What one share found: the reducers, before the worst cases are resolved. Shipped between
/// processes by loads/outcome_archive.h (a field added here is added there too).
struct EnvelopePartial {
  int first_pose = 0, end_pose = 0;
  std::array<EnvelopeBest, dynamics::kNumLegs> servo;    ///< |torque|
  std::array<EnvelopeBest, dynamics::kNumJoints> joint;  ///< |force|^2
  EnvelopeBest link;                                     ///< utilisation of the worst link
  long long cases = 0;
  int poses = 0, beyond_travel = 0, unreachable = 0, singular = 0;
  long long link_evaluations = 0;
  std::vector<double> pose_margin;  ///< [first_pose, end_pose), as EnvelopeOutcome::pose_margin
  int threads = 0;
  std::string error;  ///< the share's CSV could not be written
};
template <class A>
void io(A& a, EnvelopePartial& x) {
  fields(a, x.first_pose, x.end_pose, x.servo, x.joint, x.link, x.cases, x.poses, x.beyond_travel, x.unreachable,
         x.singular, x.link_evaluations, x.pose_margin, x.threads, x.error);
}


/// The outcome before the sweep: name, input, totals and where the rows go (a temporary file
/// unless the case names one). Verdict::kError (with the reason) when the grid is empty.
EnvelopeOutcome start_envelope(const dynamics::Plant& plant, const EnvelopeCase& c);
/// Sweeps one share. Never throws for the case's own problems (they come back in `error`).
EnvelopePartial run_envelope_share(const dynamics::Plant& plant, const EnvelopeCase& c, const EnvelopeShare& share,
                                   Progress* progress = nullptr);
/// Merges the shares (in pose order, covering the grid; their rows already in
/// out.results_path), resolves the worst cases, the heat maps and the self-check (on
/// `threads` TBB threads, 0: the case's) and sets the verdict. `sweep_seconds` is the wall time
/// of the sweep, reported in `timing`.
void finish_envelope(const dynamics::Plant& plant, const EnvelopeCase& c, const std::vector<EnvelopePartial>& shares,
                     double sweep_seconds, int threads, Progress* progress, EnvelopeOutcome& out);

/// The envelope's cost before it runs: its cases, the time at the rates docs/envelope.md
/// measured (with rows: 650,000 cases/s a core; without: 3.8 million), the memory of its
/// per-pose and per-case tables, and the rows' file at 41 bytes a case.
SizeEstimate estimate_envelope(const dynamics::Plant& plant, const EnvelopeCase& c, int threads);

class EnvelopeAnalysis final : public Analysis {
 public:
  /// The `type:` of its cases in a study, in its outcomes and in report.json.
  static constexpr const char* kType = "envelope";
  explicit EnvelopeAnalysis(EnvelopeCase c) : case_(std::move(c)) {}
  const std::string& name() const override { return case_.name; }
  const char* type() const override { return kType; }
  std::unique_ptr<Outcome> blank_outcome(const RunContext&) const override {
    return make_blank_outcome<EnvelopeOutcome>(case_, type());
  }
  std::unique_ptr<Outcome> run(const RunContext& context) const override {
    return std::make_unique<EnvelopeOutcome>(run_envelope(context.plant(), case_, &context.progress()));
  }
  const EnvelopeCase& spec() const { return case_; }
  /// Over several processes, each sweeps a share of the grid (loads/statics/envelope_split.cpp).
  bool splits() const override { return true; }
  std::unique_ptr<Outcome> run_split(const RunContext& context, Collective& processes) const override;
  std::optional<SizeEstimate> estimate(const dynamics::Plant& plant, int threads) const override {
    return estimate_envelope(plant, case_, threads);
  }

 private:
  EnvelopeCase case_;
};

/// One envelope share's reducers, between processes (loads/archive.h).
std::string save_envelope_partial(const EnvelopePartial& p);
EnvelopePartial load_envelope_partial(std::string_view bytes);

}  // namespace stewie::loads
