#pragma once
// Transient cases: forward dynamics of the plant with the servos driven by their position
// loops, from rest at a commanded pose, under a constant load factor or a prescribed base
// motion, with an optional step of the servo commands. Records every joint force and servo
// torque, their peaks, and how long each servo spent saturated.

#include <functional>
#include <optional>
#include <vector>

#include "dynamics/simulator.h"
#include "loads/statics/quasi_static.h"
#include "loads/archive.h"

namespace stewie::loads {

struct ServoStep {
  double at_s = 0.0;
  PoseSpec pose;
};

struct TransientCase {
  std::string name;
  double duration_s = 1.0;
  std::shared_ptr<const dynamics::BaseMotion> base;
  std::string base_description;  ///< "load factor [0, 0, -12] g" or the CSV's path
  Eigen::Vector3d load_factor_g = Eigen::Vector3d::Zero();  ///< when the base motion is constant
  dynamics::Payload payload;
  PoseSpec pose;  ///< commanded and initial pose, at rest
  std::optional<ServoStep> servo_step;
  dynamics::PlantKind plant = dynamics::PlantKind::kSimbody;
  double output_hz = 1000.0;
  double factor_of_safety = 1.5;
};

/// One output row.
struct TransientSample {
  double t_s = 0.0;
  Eigen::Vector3d p_BP_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d servo_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d command_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_Nm = Eigen::Vector3d::Zero();       ///< the motors'
  Eigen::Vector3d gear_torque_Nm = Eigen::Vector3d::Zero();  ///< the output shafts' (gear trains')
  std::array<Eigen::Vector3d, dynamics::kNumJoints> joint_force_B_N;
};
template <class A>
void io(A& a, TransientSample& x) {
  fields(a, x.t_s, x.p_BP_B, x.rpy_rad, x.servo_rad, x.command_rad, x.rate_radps, x.torque_Nm, x.joint_force_B_N,
         x.gear_torque_Nm);
}


struct TransientServoPeak {
  std::string name;
  double torque_Nm = 0.0;  ///< the largest |torque|, with its sign
  double at_s = 0.0;
  double margin = 0.0;     ///< stall / (fos |torque|) - 1
  /// The output shaft's (gear train's) largest |torque|, with its sign: the motor's less the
  /// rotor's inertia torque; against the gear strength.
  double gear_torque_Nm = 0.0;
  double gear_at_s = 0.0;
  double gear_margin = 0.0;
  double saturated_s = 0.0;         ///< time the servo's drive spent at its stall torque
  double max_deflection_rad = 0.0;  ///< largest |angle - command|
  double min_angle_rad = 0.0, max_angle_rad = 0.0;  ///< the range its crank swept
  bool beyond_travel = false;       ///< pushed outside its travel (it would hit its stops)
};
template <class A>
void io(A& a, TransientServoPeak& x) {
  fields(a, x.name, x.torque_Nm, x.at_s, x.margin, x.saturated_s, x.max_deflection_rad, x.min_angle_rad, x.max_angle_rad,
         x.beyond_travel, x.gear_torque_Nm, x.gear_at_s, x.gear_margin);
}


struct TransientJointPeak {
  std::string name;
  double force_N = 0.0;  ///< largest |force|
  double at_s = 0.0;
};
template <class A>
void io(A& a, TransientJointPeak& x) { fields(a, x.name, x.force_N, x.at_s); }


/// The other plant's accelerations and reactions, recomputed at sampled states of this run:
/// relative differences (accelerations against max(|qddot|, 1 rad/s^2), forces against
/// max(largest joint force, 0.01 N)).
struct PlantSelfCheck {
  std::string against;  ///< "simbody" or "fast"
  int sampled = 0;
  double worst_relative_difference = 0.0;
};
template <class A>
void io(A& a, PlantSelfCheck& x) { fields(a, x.against, x.sampled, x.worst_relative_difference); }


/// Its results are shipped between processes with the fields STEWIE_OUTCOME_FIELDS lists in its .cpp: a field added here
/// is added there too.
struct TransientOutcome final : Outcome {
  void save_results(ArchiveWriter& a) const override;
  void load_results(ArchiveReader& a) override;
  TransientCase input;
  std::vector<TransientSample> samples;
  std::vector<TransientServoPeak> servo_peaks;
  std::vector<TransientJointPeak> joint_peaks;
  PlantSelfCheck self_check;
  double stall_torque_Nm = 0.0;
  double gear_strength_Nm = 0.0;  ///< what gear margins are against
  long integrator_steps = 0;
  double simulated_s = 0.0;
  double wall_s = 0.0;
};

class TransientAnalysis final : public Analysis {
 public:
  /// The `type:` of its cases in a study, in its outcomes and in report.json.
  static constexpr const char* kType = "transient";
  explicit TransientAnalysis(TransientCase c) : case_(std::move(c)) {}
  const std::string& name() const override { return case_.name; }
  const char* type() const override { return kType; }
  std::unique_ptr<Outcome> blank_outcome(const RunContext&) const override {
    return make_blank_outcome<TransientOutcome>(case_, type());
  }
  std::unique_ptr<Outcome> run(const RunContext& context) const override;
  const TransientCase& spec() const { return case_; }

 private:
  TransientCase case_;
};

/// Runs a transient case (what TransientAnalysis::run does). `on_sample`, when given, sees the
/// plant's whole state at every output sample (an FE case picks its instant from them).
TransientOutcome simulate(const dynamics::Plant& plant, const TransientCase& c, Progress* progress = nullptr,
                          const std::function<void(const dynamics::SimSample&)>& on_sample = {});

/// The fast plant's and Simbody's accelerations and joint forces at one state, compared as in
/// PlantSelfCheck: the relative difference.
double plant_difference(const dynamics::Plant& plant, const dynamics::Payload& payload, const dynamics::SimSample& s);

}  // namespace stewie::loads
