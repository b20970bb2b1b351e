#pragma once
// Quasi-static load cases: the servos hold a pose while an apparent gravity (a load factor),
// a payload and a plate force act. Produces every joint reaction and the margins. Rigid by
// default (the servos locked at the pose); with `compliant`, the servos hold the pose's
// commands through their position loops and the plate sags into the compliant equilibrium.

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "dynamics/equilibrium.h"
#include "loads/analysis.h"
#include "loads/margins.h"
#include "loads/archive.h"
#include "loads/statics/link_loads.h"

namespace stewie::loads {

/// Below this sigma_min/sigma_max the locked mechanism is singular: the plate could move with
/// the servos held and the reactions are unbounded. Well-conditioned poses of STEWIE sit near
/// 0.1; 1e-8 leaves room for poses that are merely poor, which show as large forces. The
/// quasi-static case and the envelope's kernel both use it.
inline constexpr double kSingularConditioning = 1e-8;

/// Where the plate is held: by a tilt and heave (solved by inverse kinematics), or by servo
/// angles (forward kinematics).
struct PoseSpec {
  enum class Kind { kTiltHeave, kServoAngles } kind = Kind::kTiltHeave;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double heave_m = 0.0;  ///< from the home pose, along base z
  Eigen::Vector3d servo_rad = Eigen::Vector3d::Zero();
};

struct QuasiStaticCase {
  std::string name;
  Eigen::Vector3d gravity_B_mps2 = Eigen::Vector3d::Zero();   ///< apparent gravity, base frame
  dynamics::Payload payload;                                  ///< fixed to the plate
  Eigen::Vector3d plate_force_B_N = Eigen::Vector3d::Zero();  ///< at the plate point
  PoseSpec pose;
  double factor_of_safety = 1.5;
  StrengthFactors strength;  ///< yield and ultimate factors for the link, shaft and joint checks
  bool compliant = false;  ///< solve the servos' compliant equilibrium (KINSOL)
};

struct ServoMargin {
  std::string name;
  double torque_Nm = 0.0;        ///< the motor's torque on the servo coordinate (what back-drives or stalls it)
  double stall_torque_Nm = 0.0;
  double margin = 0.0;           ///< the motor's: against stall_torque_Nm
  /// The output shaft's torque on the crank, between crank and gears: the motor's less the
  /// rotor's inertia torque J_rotor servo_accel (equal to torque_Nm at rest).
  double gear_torque_Nm = 0.0;
  double gear_strength_Nm = 0.0;  ///< servo.gear_strength_Nm
  double gear_margin = 0.0;       ///< the gear train's: against gear_strength_Nm
  /// Compliant cases: the servo's angle less its command (negative: the load pushed it down).
  double deflection_rad = std::numeric_limits<double>::quiet_NaN();
};
template <class A>
void io(A& a, ServoMargin& x) {
  fields(a, x.name, x.torque_Nm, x.stall_torque_Nm, x.margin, x.deflection_rad, x.gear_torque_Nm, x.gear_strength_Nm,
         x.gear_margin);
}


/// The rated-capacity check, and the capacity the model itself supports. A robot without a
/// rating (Robot::capacity_N empty) has `rated` false: no basis, no allowable, no margin (it
/// stays infinite and governs nothing), and the report says there is no capacity check;
/// applied_N is then the plate load along its normal, model_limited_N and limiting as always.
struct Capacity {
  bool rated = false;       ///< the robot declares a rated capacity, so it is checked
  std::string basis;        ///< "whole_robot" or "per_leg"; "" when not rated
  bool includes_factor_of_safety = false;
  double allowable_N = 0.0;  ///< the rating (0 when not rated: read `rated` first)
  /// whole_robot (and no rating): the legs' resultant on the plate along the plate's normal
  /// (the direction the rating is made in); per_leg: the largest rod axial force.
  double applied_N = 0.0;
  double lateral_N = 0.0;   ///< whole_robot: the resultant across the plate (not covered by the rating)
  std::string applied_where;
  double margin = std::numeric_limits<double>::infinity();
  /// The plate load at which the first servo, link, shaft or joint reaches its allowable (no
  /// factor), all of the case's loads scaled together; and that element.
  double model_limited_N = 0.0;
  std::string limiting;
};
template <class A>
void io(A& a, Capacity& x) {
  fields(a, x.rated, x.basis, x.includes_factor_of_safety, x.allowable_N, x.applied_N, x.lateral_N, x.applied_where, x.margin,
         x.model_limited_N, x.limiting);
}


/// Independent checks computed for every case (not inputs to the verdict).
struct CaseChecks {
  double equilibrium_residual = 0.0;   ///< |sum servo reactions + loads| / |loads|
  double plate_free_reaction_N = 0.0;  ///< force across the plate's Free mobilizer (should be 0)
  double constraint_error_m = 0.0;
  double locked_conditioning = 0.0;    ///< 0 = singular pose
  /// Compliant cases: |Simbody's holding torque - the servo law's torque| at the answer.
  double compliant_residual_Nm = std::numeric_limits<double>::quiet_NaN();
};
template <class A>
void io(A& a, CaseChecks& x) {
  fields(a, x.equilibrium_residual, x.plate_free_reaction_N, x.constraint_error_m, x.locked_conditioning,
         x.compliant_residual_Nm);
}


struct CompliantResult {
  bool equilibrium = false;
  std::string reason;                 ///< when there is none
  /// No equilibrium near the commands, but the overpowered servos come to rest back-driven, at
  /// this pose (sag_m and tilt_change_rad then describe it).
  std::optional<dynamics::Configuration> back_driven_rest;
  dynamics::Configuration commanded;  ///< the pose the servos were commanded to
  long iterations = 0;
  double sag_m = 0.0;                 ///< plate point drop along base z, from the commanded pose
  double tilt_change_rad = 0.0;       ///< angle between the commanded and deflected plate normals
};
template <class A>
void io(A& a, CompliantResult& x) {
  fields(a, x.equilibrium, x.reason, x.back_driven_rest, x.commanded, x.iterations, x.sag_m, x.tilt_change_rad);
}


/// Its results are shipped between processes with the fields STEWIE_OUTCOME_FIELDS lists in its .cpp: a field added here
/// is added there too.
struct QuasiStaticOutcome final : Outcome {
  void save_results(ArchiveWriter& a) const override;
  void load_results(ArchiveReader& a) override;
  QuasiStaticCase input;
  const dynamics::Robot* robot = nullptr;  ///< the plant's, for drawings: valid while the plant lives
  dynamics::Configuration config;  ///< the pose the loads act in (the deflected one if compliant)
  Eigen::Vector3d plate_rpy_rad = Eigen::Vector3d::Zero();
  std::vector<dynamics::JointReaction> joints;  ///< empty when the case could not be evaluated
  std::vector<ServoMargin> servos;
  Capacity capacity;
  std::vector<LinkResult> links;  ///< cranks and rods: sections, stresses, margins, buckling
  std::vector<ShaftResult> servo_shafts;
  std::vector<JointCheck> joint_checks;
  CaseChecks checks;
  std::optional<CompliantResult> compliant;

  const ServoMargin& weakest_servo() const;
  const dynamics::JointReaction& most_loaded_joint() const;
};

/// The payload body `body` with its mass made `mass_kg`: the same centre of mass, its inertia
/// scaled in proportion (the same shape, its density scaled; zero if `body` has no mass). A
/// mass of 0 or less is no payload (Payload::point(0)). What the sizing varies.
dynamics::Payload scaled_payload(const dynamics::Payload& body, double mass_kg);

/// Fills a servo's gear-train check: the output shaft's torque |gear_torque_Nm| (a peak or a
/// static plus 3 sigma, as the case takes its motor torque) against the gear strength.
inline void set_gear_margin(ServoMargin* s, double gear_strength_Nm, double fos, double gear_torque_Nm) {
  s->gear_torque_Nm = gear_torque_Nm;
  s->gear_strength_Nm = gear_strength_Nm;
  s->gear_margin = margin_of_safety(gear_strength_Nm, fos, std::abs(gear_torque_Nm));
}

/// Pose for a case, by inverse or forward kinematics, or the reason it has none.
dynamics::KinematicsResult resolve_pose(const dynamics::Kinematics& kin, const PoseSpec& pose);

/// Evaluates one case. Never throws for a case's own problems (unreachable, singular, no
/// equilibrium): those come back in the verdict with the reason, naming the case.
QuasiStaticOutcome evaluate(const dynamics::Plant& plant, const QuasiStaticCase& c);

class QuasiStaticAnalysis final : public Analysis {
 public:
  /// The `type:` of its cases in a study, in its outcomes and in report.json.
  static constexpr const char* kType = "quasi_static";
  explicit QuasiStaticAnalysis(QuasiStaticCase c) : case_(std::move(c)) {}
  const std::string& name() const override { return case_.name; }
  const char* type() const override { return kType; }
  std::unique_ptr<Outcome> blank_outcome(const RunContext& context) const override {
    auto o = make_blank_outcome<QuasiStaticOutcome>(case_, type());
    o->robot = &context.plant().robot();
    return o;
  }
  std::unique_ptr<Outcome> run(const RunContext& context) const override;
  const QuasiStaticCase& spec() const { return case_; }

 private:
  QuasiStaticCase case_;
};

}  // namespace stewie::loads
