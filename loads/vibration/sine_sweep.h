#pragma once
// Sine sweep cases: the steady response of the linear model to a sinusoidal base acceleration
// swept over frequency: the plate's acceleration relative to the base, every servo's torque and
// every joint's force, their peaks, and the margins at the peak load (the static load plus the
// dynamic amplitude, in the worst phase).

#include "loads/vibration/vibration.h"
#include "loads/archive.h"

namespace stewie::loads {

struct SineSweepCase {
  std::string name;
  VibrationBase base;
  Eigen::Vector3d direction_B = Eigen::Vector3d::UnitZ();
  std::vector<std::pair<double, double>> amplitude_g;  ///< (Hz, g): log-log between, held beyond
  double f_min_Hz = 5.0, f_max_Hz = 2000.0;
  int points_per_decade = 100;
};

/// The table's amplitude at f, g.
double sweep_amplitude_g(const std::vector<std::pair<double, double>>& table, double f_Hz);

struct SweepPeak {
  std::string name;
  double value = 0.0;  ///< the largest amplitude (g, N m or N)
  double at_Hz = 0.0;
};
template <class A>
void io(A& a, SweepPeak& x) { fields(a, x.name, x.value, x.at_Hz); }


/// Its results are shipped between processes with the fields STEWIE_OUTCOME_FIELDS lists in its .cpp: a field added here
/// is added there too.
struct SineSweepOutcome final : Outcome {
  void save_results(ArchiveWriter& a) const override;
  void load_results(ArchiveReader& a) override;
  SineSweepCase input;
  std::vector<double> f_Hz, input_g;
  std::vector<double> plate_rel_accel_g;  ///< |amplitude| of the plate's acceleration relative to the base
  std::array<std::vector<double>, dynamics::kNumLegs> servo_torque_Nm;  ///< amplitudes, the motors'
  std::array<std::vector<double>, dynamics::kNumLegs> gear_torque_Nm;   ///< amplitudes, the output shafts' (gear trains')
  std::array<std::vector<double>, dynamics::kNumJoints> joint_force_N;  ///< |amplitude| (vector)
  SweepPeak plate_peak;
  std::vector<SweepPeak> servo_peaks, gear_peaks, joint_peaks;
  /// At the peak load: |static| + amplitude, at its worst frequency (the motor's in torque_Nm,
  /// the gear train's in gear_torque_Nm, each at its own worst frequency).
  std::vector<ServoMargin> servos;
  std::vector<SweepPeak> joint_peak_loads;  ///< max over frequency and phase of |static + dynamic|
  std::vector<double> static_servo_torque_Nm;
};

class SineSweepAnalysis final : public Analysis {
 public:
  /// The `type:` of its cases in a study, in its outcomes and in report.json.
  static constexpr const char* kType = "sine_sweep";
  explicit SineSweepAnalysis(SineSweepCase c) : case_(std::move(c)) {}
  const std::string& name() const override { return case_.name; }
  const char* type() const override { return kType; }
  std::unique_ptr<Outcome> blank_outcome(const RunContext&) const override {
    return make_blank_outcome<SineSweepOutcome>(case_, type());
  }
  std::unique_ptr<Outcome> run(const RunContext& context) const override;
  std::optional<SizeEstimate> estimate(const dynamics::Plant&, int) const override {
    // Per point: the input, the plate, 3 servo torques, 9 joint forces and their phases.
    return estimate_frequency_grid(case_.f_min_Hz, case_.f_max_Hz, case_.points_per_decade, 40);
  }

 private:
  SineSweepCase case_;
};

SineSweepOutcome sine_sweep(const dynamics::Plant& plant, const SineSweepCase& c, Progress* progress = nullptr);

}  // namespace stewie::loads
