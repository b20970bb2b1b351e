#pragma once
// Flight cases: a whole rocket flight (loads/flight_profile.h) with the firmware in the loop
// (loads/sitl.h), or with the servos holding home (controller off, to show what the
// controller buys). Reports the tilt the plate actually holds against its reference, per
// phase; the apparent load on the plate; every servo's peak torque and margin; every joint's
// peak force; the firmware's fault counters; and that no bad pulse ever reached a servo.

#include <optional>
#include <vector>

#include "loads/analysis.h"
#include "loads/flight_profile.h"
#include "loads/sitl.h"

namespace stewie::loads {

struct FlightCase {
  std::string name;
  std::shared_ptr<const FlightProfile> profile;
  std::string profile_description;  ///< "altair", "openrocket_csv flights/x.csv", ...
  bool controller = true;           ///< sitl | pil: the firmware flies; off: the servos hold home
  /// Processor in the loop: the firmware's Cortex-M7 image under QEMU (loads/pil.h) instead of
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
  double load_g = 0.0;         ///< |specific force| at the plate point, in g
  Eigen::Vector3d servo_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d command_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_Nm = Eigen::Vector3d::Zero();
  Eigen::Vector3d plate_rpy_rad = Eigen::Vector3d::Zero();  ///< plate in the base frame
  std::array<double, dynamics::kNumJoints> joint_force_N{};
  uint32_t status = 0;  ///< the controller's status bits (0 when off)
  std::string faults;   ///< the faults active
};

struct FlightPhaseStats {
  std::string name;
  double start_s = 0.0, end_s = 0.0;
  double tilt_max_rad = 0.0, tilt_rms_rad = 0.0, tilt_max_at_s = 0.0;
  double base_tilt_max_rad = 0.0;  ///< the demand: how far the base leaned from the reference
  double max_load_g = 0.0;
  double peak_servo_torque_Nm = 0.0;  ///< largest |torque| of any servo
  double saturation_s = 0.0;
  bool limited = false;               ///< the tilt limit applies in this phase
};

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

struct FlightJointPeak {
  std::string name;
  double peak_force_N = 0.0;
  double at_s = 0.0;
};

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

/// Its results are shipped between processes by loads/outcome_archive.cpp: a field added here
/// is added there too.
struct FlightOutcome : Outcome {
  FlightCase input;
  double duration_s = 0.0;
  double max_load_g = 0.0, max_load_at_s = 0.0;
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
};

/// The tilt between the plate's normal and the reference at one instant: the ground's
/// vertical (gravity reference) or the base's normal (rocket reference).
double plate_tilt_rad(const Eigen::Quaterniond& q_WB, const Eigen::Matrix3d& R_BP, control::LevelReference reference);

FlightOutcome fly(const dynamics::Plant& plant, const FlightCase& c, Progress* progress = nullptr);

class FlightAnalysis final : public Analysis {
 public:
  explicit FlightAnalysis(FlightCase c) : case_(std::move(c)) {}
  const std::string& name() const override { return case_.name; }
  const char* type() const override { return "flight"; }
  std::unique_ptr<Outcome> blank_outcome(const RunContext&) const override {
    return make_blank_outcome<FlightOutcome>(case_, type());
  }
  std::unique_ptr<Outcome> run(const RunContext& context) const override;

 private:
  FlightCase case_;
};

}  // namespace stewie::loads
