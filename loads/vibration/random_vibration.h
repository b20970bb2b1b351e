#pragma once
// Random vibration cases: the linear model's response to a random base acceleration of a given
// ASD (GEVS, or a table): response spectral densities, RMS and 3-sigma values of the plate's
// acceleration, every servo's torque and every joint's force, margins at the static load plus
// 3 sigma, and Miles' equation for each dominant mode beside the full integral.

#include "loads/vibration/psd.h"
#include "loads/vibration/vibration.h"
#include "loads/archive.h"

namespace stewie::loads {

struct RandomVibrationCase {
  std::string name;
  VibrationBase base;
  Eigen::Vector3d direction_B = Eigen::Vector3d::UnitZ();
  Psd psd;
  int points_per_decade = 200;
};

struct RandomServo {
  std::string name;
  double torque_static_Nm = 0.0;
  double torque_rms_Nm = 0.0;
  double torque_3sigma_Nm = 0.0;
  double stall_torque_Nm = 0.0;
  double margin = 0.0;  ///< stall / (fos (|static| + 3 sigma)) - 1
  /// The output shaft's torque (between crank and gears): the motor's less the rotor's inertia
  /// torque. Its static value is the motor's.
  double gear_torque_rms_Nm = 0.0;
  double gear_torque_3sigma_Nm = 0.0;
  double gear_strength_Nm = 0.0;
  double gear_margin = 0.0;  ///< gear strength / (fos (|static| + gear 3 sigma)) - 1
};
template <class A>
void io(A& a, RandomServo& x) {
  fields(a, x.name, x.torque_static_Nm, x.torque_rms_Nm, x.torque_3sigma_Nm, x.stall_torque_Nm, x.margin,
         x.gear_torque_rms_Nm, x.gear_torque_3sigma_Nm, x.gear_strength_Nm, x.gear_margin);
}


struct RandomJoint {
  std::string name;
  double force_static_N = 0.0;
  Eigen::Vector3d force_rms_N = Eigen::Vector3d::Zero();  ///< per component, B
  double force_3sigma_N = 0.0;  ///< 3 x the RMS of the force vector's length change bound: 3 sqrt(sum of variances)
};
template <class A>
void io(A& a, RandomJoint& x) { fields(a, x.name, x.force_static_N, x.force_rms_N, x.force_3sigma_N); }


/// Miles' single-mode estimate of the plate's RMS acceleration along the excitation, beside
/// the full integral: Grms = sqrt(pi / 2 f Q ASD(f)), Q = 1 / (2 zeta).
struct MilesCheck {
  double frequency_Hz = 0.0;
  double q = 0.0;
  double asd_g2_per_Hz = 0.0;
  double effective_mass_fraction = 0.0;  ///< of the moving mass, along the excitation
  double grms_miles = 0.0;
  double grms_full = 0.0;  ///< the full integral (all modes)
  double ratio = 0.0;      ///< miles / full
};
template <class A>
void io(A& a, MilesCheck& x) {
  fields(a, x.frequency_Hz, x.q, x.asd_g2_per_Hz, x.effective_mass_fraction, x.grms_miles, x.grms_full, x.ratio);
}


/// Its results are shipped between processes with the fields STEWIE_OUTCOME_FIELDS lists in its .cpp: a field added here
/// is added there too.
struct RandomVibrationOutcome final : Outcome {
  void save_results(ArchiveWriter& a) const override;
  void load_results(ArchiveReader& a) override;
  RandomVibrationCase input;
  double input_grms = 0.0;
  Eigen::Vector3d plate_accel_grms = Eigen::Vector3d::Zero();  ///< absolute, per axis of B
  std::vector<RandomServo> servos;
  std::vector<RandomJoint> joints;
  std::vector<MilesCheck> miles;
  // Spectra for the report.
  std::vector<double> f_Hz, input_g2_per_Hz;
  std::array<std::vector<double>, 3> plate_g2_per_Hz;
  std::array<std::vector<double>, dynamics::kNumLegs> servo_Nm2_per_Hz;
};

class RandomVibrationAnalysis final : public Analysis {
 public:
  /// The `type:` of its cases in a study, in its outcomes and in report.json.
  static constexpr const char* kType = "random_vibration";
  explicit RandomVibrationAnalysis(RandomVibrationCase c) : case_(std::move(c)) {}
  const std::string& name() const override { return case_.name; }
  const char* type() const override { return kType; }
  std::unique_ptr<Outcome> blank_outcome(const RunContext&) const override {
    return make_blank_outcome<RandomVibrationOutcome>(case_, type());
  }
  std::unique_ptr<Outcome> run(const RunContext& context) const override;
  std::optional<SizeEstimate> estimate(const dynamics::Plant&, int) const override {
    // Per point: the input and the response spectra of the plate, servos and joints.
    return estimate_frequency_grid(case_.psd.f_min(), case_.psd.f_max(), case_.points_per_decade, 40);
  }

 private:
  RandomVibrationCase case_;
};

RandomVibrationOutcome random_vibration(const dynamics::Plant& plant, const RandomVibrationCase& c, Progress* progress = nullptr);

}  // namespace stewie::loads
