#pragma once
// Flight cases: a whole rocket flight (loads/flight/flight_profile.h) with the firmware in the loop
// (loads/loop/sitl.h), or with the servos holding home (controller off, to show what the
// controller buys). Reports the tilt the plate actually holds against its reference, per
// phase; the apparent load on the plate; every servo's peak torque and margin; every joint's
// peak force; the firmware's fault counters; and that no bad pulse ever reached a servo.

#include <limits>
#include <optional>
#include <vector>

#include "loads/analysis.h"
#include "loads/archive.h"
#include "loads/flight/flight_profile.h"
#include "loads/loop/sitl.h"

namespace stewie::control {
// The controller's fault counters, which a flight outcome holds (control/ knows no archives;
// the function sits in control's namespace so that the archive's templates find it).
template <class A>
void io(A& a, FaultCounters& x) {
  loads::fields(a, x.imu_stale, x.imu_nan, x.imu_range, x.imu_stuck, x.output_saturated, x.deadline_missed, x.held_steps,
                x.safe_steps, x.unaligned_steps, x.resets, x.steps);
}
}  // namespace stewie::control

namespace stewie::loads {

struct FlightCase {
  std::string name;
  std::shared_ptr<const FlightProfile> profile;
  std::string profile_description;  ///< "altair", "openrocket_csv flights/x.csv", ...
  bool controller = true;           ///< sitl | pil: the firmware flies; off: the servos hold home
  /// Processor in the loop: the firmware's Cortex-M7 image under QEMU (loads/loop/pil.h) instead of
  /// the host build of the same source.
  bool pil = false;
  /// Tests only: the image flies this configuration instead of the host build's (SitlConfig).
  std::optional<control::ControllerConfig> pil_image_controller;
  dynamics::Payload payload;
  dynamics::PlantKind plant = dynamics::PlantKind::kFast;
  uint64_t seed = 1;
  std::vector<FaultSpec> faults;
  control::ErrorMode error_mode = control::ErrorMode::kSigned;
  control::LevelReference reference = control::LevelReference::kGravity;
  std::optional<double> tilt_limit_rad;  ///< fails beyond it
  std::vector<std::string> tilt_limit_phases;  ///< where the limit applies (empty: everywhere)
  double output_hz = 100.0;              ///< rows of the samples file
  std::optional<double> duration_s;      ///< fly only this much of the profile (default: all of it)
  /// The first seconds on the pad are the controller levelling the plate from its power-on
  /// pose: a phase of their own ("startup"), so that "pad" shows what it holds once it has.
  double startup_s = 10.0;
  double factor_of_safety = 1.5;
  /// The plant's integrator accuracy (SitlConfig's defaults; tests tighten it).
  double relative_tolerance = SitlConfig{}.relative_tolerance;
  double angle_tolerance_rad = SitlConfig{}.angle_tolerance_rad;
};

/// One row of the samples file (at output_hz).
struct FlightSample {
  double t_s = 0.0;
  double tilt_rad = 0.0;       ///< the plate against its reference
  double base_tilt_rad = 0.0;  ///< the base against the same reference (what the controller corrects)
  double load_g = 0.0;         ///< |specific force| at the plate's centre, in g
  Eigen::Vector3d servo_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d command_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_Nm = Eigen::Vector3d::Zero();
  Eigen::Vector3d plate_rpy_rad = Eigen::Vector3d::Zero();  ///< plate in the base frame
  std::array<double, dynamics::kNumJoints> joint_force_N{};
  uint32_t status = 0;  ///< the controller's status bits (0 when off)
  std::string faults;   ///< the faults active
  bool in_model_range = true;  ///< false: the mechanism was outside the model's range (FlightOutcome::outside_range_s)
};
template <class A>
void io(A& a, FlightSample& x) {
  fields(a, x.t_s, x.tilt_rad, x.base_tilt_rad, x.load_g, x.servo_rad, x.command_rad, x.torque_Nm, x.plate_rpy_rad,
         x.joint_force_N, x.status, x.faults, x.in_model_range);
}


struct FlightPhaseStats {
  std::string name;
  double start_s = 0.0, end_s = 0.0;
  double tilt_max_rad = 0.0, tilt_rms_rad = 0.0, tilt_max_at_s = 0.0;
  double base_tilt_max_rad = 0.0;  ///< the demand: how far the base leaned from the reference
  double max_load_g = 0.0;         ///< the base's (the rocket's) peak specific force, from the profile's samples
  double plate_max_load_g = 0.0;   ///< the plate's, at its centre, from the loop
  double peak_servo_torque_Nm = 0.0;  ///< largest |torque| of any servo
  double saturation_s = 0.0;
  bool limited = false;               ///< the tilt limit applies in this phase
};
template <class A>
void io(A& a, FlightPhaseStats& x) {
  fields(a, x.name, x.start_s, x.end_s, x.tilt_max_rad, x.tilt_rms_rad, x.tilt_max_at_s, x.base_tilt_max_rad, x.max_load_g,
         x.plate_max_load_g, x.peak_servo_torque_Nm, x.saturation_s, x.limited);
}


struct FlightServoPeak {
  std::string name;
  double peak_torque_Nm = 0.0;  ///< the motor's largest |torque|, with its sign
  double at_s = 0.0;
  double margin = 0.0;          ///< the motor's, against stall
  /// The output shaft's (gear train's) largest |torque|, with its sign: the motor's less the
  /// rotor's inertia torque; its margin is against the gear strength.
  double gear_peak_torque_Nm = 0.0;
  double gear_at_s = 0.0;
  double gear_margin = 0.0;
  double saturated_s = 0.0;
};
template <class A>
void io(A& a, FlightServoPeak& x) {
  fields(a, x.name, x.peak_torque_Nm, x.at_s, x.margin, x.saturated_s, x.gear_peak_torque_Nm, x.gear_at_s, x.gear_margin);
}


struct FlightJointPeak {
  std::string name;
  double peak_force_N = 0.0;
  double at_s = 0.0;
};
template <class A>
void io(A& a, FlightJointPeak& x) { fields(a, x.name, x.peak_force_N, x.at_s); }


/// Processor in the loop: what the Cortex-M7 image cost, per control step (QEMU -icount: one
/// instruction is one nanosecond of virtual time, read through SysTick, so to 40 instructions),
/// against the Teensy 4.1's budget, and how its pulses compared with the host build's.
struct PilCost {
  long control_steps = 0;
  double instructions_max = 0.0, instructions_mean = 0.0;  ///< control_task alone
  double instructions_max_at_s = 0.0;
  std::string instructions_max_phase;
  /// The most a 1 ms tick with a control step cost: every task due (IMU reads, control,
  /// servo, log) and the HAL's register model. This is what meets the budget.
  double tick_instructions_max = 0.0;
  /// 5 ms at 600 MHz at one instruction per cycle (the M7 can dual-issue; caches can stall).
  double budget_instructions = 3.0e6;
  long frames_compared = 0;   ///< servo frames whose three pulses were compared with SITL's
  long frames_differing = 0;  ///< of them, frames with any pulse different
  double wall_s = 0.0;        ///< of the flight's wall time, blocked on the link (waiting for QEMU)
};
template <class A>
void io(A& a, PilCost& x) {
  fields(a, x.control_steps, x.instructions_max, x.instructions_mean, x.instructions_max_at_s, x.instructions_max_phase,
         x.tick_instructions_max, x.budget_instructions, x.frames_compared, x.frames_differing, x.wall_s);
}


/// Its results are shipped between processes with the fields STEWIE_OUTCOME_FIELDS lists in its .cpp: a field added here
/// is added there too.
struct FlightOutcome : Outcome {
  void save_results(ArchiveWriter& a) const override;
  void load_results(ArchiveReader& a) override;
  FlightCase input;
  double duration_s = 0.0;
  /// The base's (the rocket's) peak |specific force| in g: the profile's own samples over what
  /// was flown (exactly what the OpenRocket file shows), and its time.
  double max_load_g = 0.0, max_load_at_s = 0.0;
  /// The plate's peak |specific force| at its centre, from the loop (its own motion added).
  double plate_max_load_g = 0.0, plate_max_load_at_s = 0.0;
  double tilt_max_rad = 0.0, tilt_rms_rad = 0.0, tilt_max_at_s = 0.0;
  std::string tilt_worst_phase;
  std::vector<FlightPhaseStats> phases;
  double saturation_s = 0.0;  ///< time any servo's drive was at stall
  std::vector<FlightServoPeak> servos;
  std::vector<FlightJointPeak> joints;
  control::FaultCounters counters;
  uint32_t bus_errors[2] = {0, 0};
  PulseSafety safety;
  std::vector<FlightSample> samples;
  std::vector<FlightEvent> events;
  std::vector<std::string> notes;
  double stall_torque_Nm = 0.0;
  double gear_strength_Nm = 0.0;  ///< what gear margins are against
  double wall_s = 0.0, simulated_s = 0.0;
  long plant_steps = 0;
  std::string plant_failure;  ///< the plant, or the link to the processor in the loop, could not go on (the flight stops there)
  bool link_failure = false;  ///< it was the link
  std::optional<PilCost> pil;  ///< controller: pil only
  /// Time the model spent outside its valid range (a servo past its gear train's end stop by
  /// more than kModelRangeSlack_rad, or the plate turned more than kModelRangeTilt_rad from the
  /// base), and when that began (NaN: never). Loads from those ticks are not reported: the
  /// real mechanism would have hit its stops or broken there.
  double outside_range_s = 0.0;
  double outside_range_from_s = std::numeric_limits<double>::quiet_NaN();
  /// What went wrong in the air (before a `landed` phase; the whole flight without one). Each
  /// that happened is a failing check of its own; see docs/flight.md, "Findings".
  struct Findings {
    uint32_t imu_range[2] = {0, 0};  ///< [plate, base] samples past the IMU's full scale
    uint32_t imu_stale[2] = {0, 0};  ///< control steps without a fresh sample past the timeout
    double safe_mode_s = 0.0;        ///< time the firmware held its safe output
    double end_stop_s = 0.0;         ///< time any crank was on its gear train's end stop
    uint32_t resets = 0;             ///< resets in flight (the power-up is not one)
  } findings;
  /// The crank angle (rad, signed) that used most of the servo's travel on its side, and when:
  /// margin = travel / |angle| - 1, travel being max_angle or -min_angle.
  double crank_excursion_rad = 0.0, crank_excursion_at_s = 0.0, crank_excursion_margin = 0.0;
  double crank_travel_rad = 0.0;  ///< the servo's travel on that side
  std::string crank_excursion_leg;
  /// The plate's largest drop below its home height (m) and when (in the model's range).
  double plate_drop_m = 0.0, plate_drop_at_s = 0.0;
};

template <class A>
void io(A& a, FlightOutcome::Findings& x) { fields(a, x.imu_range, x.imu_stale, x.safe_mode_s, x.end_stop_s, x.resets); }
template <class A>
void io(A& a, FlightEvent& x) { fields(a, x.name, x.t_s, x.source); }
template <class A>
void io(A& a, PulseSafety& x) { fields(a, x.pulses_written, x.pulses_out_of_range, x.non_finite_commands); }


/// How far past its end stop a servo may be pressed before the model leaves its range: the stop
/// is a stiff spring, which a stalled servo deflects by under 0.5 deg.
inline constexpr double kModelRangeSlack_rad = 0.0349066;  // 2 deg
/// The plate's largest rotation from the base that the 3-RRS's links allow: its workspace is
/// about +-30 deg; past 60 deg the links would have crossed.
inline constexpr double kModelRangeTilt_rad = 1.0471976;  // 60 deg

/// The tilt between the plate's normal and the reference at one instant: the ground's
/// vertical (gravity reference) or the base's normal (rocket reference).
double plate_tilt_rad(const Eigen::Quaterniond& q_WB, const Eigen::Matrix3d& R_BP, control::LevelReference reference);

FlightOutcome fly(const dynamics::Plant& plant, const FlightCase& c, Progress* progress = nullptr);

class FlightAnalysis final : public Analysis {
 public:
  /// The `type:` of its cases in a study, in its outcomes and in report.json.
  static constexpr const char* kType = "flight";
  explicit FlightAnalysis(FlightCase c) : case_(std::move(c)) {}
  const std::string& name() const override { return case_.name; }
  const char* type() const override { return kType; }
  std::unique_ptr<Outcome> blank_outcome(const RunContext&) const override {
    return make_blank_outcome<FlightOutcome>(case_, type());
  }
  std::unique_ptr<Outcome> run(const RunContext& context) const override;

 private:
  FlightCase case_;
};

}  // namespace stewie::loads
