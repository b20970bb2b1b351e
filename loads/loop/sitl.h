#pragma once
// Software in the loop: the firmware's own flight application (firmware/app, unchanged) on the
// simulator's HAL, closed around a plant. One tick is one millisecond, the firmware's tick:
//
//   plant (fast | simbody) --motion--> two MPU6050 models (bias, noise, DLPF, 1 kHz)
//     --SimHal registers--> FlightApp: driver, attitude filters, estimator, PIDs (200 Hz)
//     --PWM pulses, 50 Hz--> servo model (frame, dead band, speed, torque) --> plant
//
// The plate IMU sits off the plate's centre, so it reads the plate's rotating-frame terms
// (SimSample::specific_force_P); the base IMU reads the base's at its own mount point.
// Faults are injected where they happen: in the sensor (NaN, stuck), on the bus (dropout, bus
// errors), in a servo (stall: limp; jam: locked), and in the power (a brownout: the
// application stops, the servos get no pulses and go limp, then it restarts from scratch).
// Every pulse the firmware writes is checked against the servo's range; a non-finite angle
// command is counted too. Neither may ever happen.

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/flight_controller.h"
#include "dynamics/imu_model.h"
#include "dynamics/plant.h"
#include "geometry/units.h"

namespace stewie::firmware::lockstep {
class Target;
struct Request;
struct Reply;
}  // namespace stewie::firmware::lockstep

namespace stewie::loads {
class PilLink;

enum class FaultKind { kImuNan, kImuStuck, kImuDropout, kImuBusErrors, kServoStall, kServoJam, kBrownout };

struct FaultSpec {
  FaultKind kind = FaultKind::kImuNan;
  int target = 0;  ///< IMU: 0 plate, 1 base; servo: the leg (0-based); brownout: unused
  double at_s = 0.0;
  double duration_s = std::numeric_limits<double>::infinity();  ///< infinite: to the end
  /// "imu_plate_nan", "servo_jam" ...: the names a study file uses.
  std::string kind_name() const;
  std::string describe() const;  ///< "servo_jam on leg2 at 3.0 s for 0.5 s"
};

/// Parses "imu_plate_nan" etc.; false when unknown. The list of names, for messages.
bool parse_fault_kind(const std::string& name, FaultKind* kind, int* target);
const char* fault_kind_names();

struct SitlConfig {
  control::ControllerConfig controller;  ///< the firmware's (firmware/app/stewie_params.cpp), or tuned
  bool controller_on = true;             ///< off: no firmware, the servos hold their home pulses
  /// Processor in the loop: the firmware's Cortex-M7 image under QEMU flies (loads/loop/pil.h); the
  /// host build runs beside it on the same requests, and every servo frame's pulses are compared.
  bool pil = false;
  /// Tests only: the image flies this configuration instead of `controller` (the host build
  /// beside it keeps `controller`), to show that a difference between the two is caught.
  std::optional<control::ControllerConfig> pil_image_controller;
  dynamics::PlantKind plant = dynamics::PlantKind::kFast;
  dynamics::Payload payload;
  uint64_t seed = 1;
  std::vector<FaultSpec> faults;
  /// The plant's integrator accuracy (SimSetup). A flight's signals are IMU counts (0.06 deg/s,
  /// 4.8 mg) and servo pulses (0.03 deg); 1e-4 relative and 1e-6 rad are far below both (a test
  /// flies the same flight at 100 times tighter tolerances, and on Simbody's plant, and compares).
  double relative_tolerance = 1e-4;
  double angle_tolerance_rad = 1e-6;
};

/// Processor in the loop: the image's cost per control step, and how its pulses compared.
struct PilStats {
  long control_steps = 0;
  double instructions_sum = 0.0;
  uint32_t instructions_max = 0;      ///< control_task alone
  double instructions_max_at_s = 0.0;
  uint32_t tick_instructions_max = 0;  ///< a whole tick with a control step: every task, the HAL
  long frames_compared = 0;
  long frames_differing = 0;
  double first_difference_s = -1.0;  ///< when a frame first differed (-1: never)
  double wall_s = 0.0;               ///< waiting for QEMU
};

/// Safety of what reached the servos: both must stay zero.
struct PulseSafety {
  long pulses_written = 0;
  long pulses_out_of_range = 0;     ///< outside the servo's [min, max] pulse
  long non_finite_commands = 0;     ///< a NaN or infinite angle out of the controller
};

class Sitl {
 public:
  /// Starts at rest on the base motion's first sample: the servos at home, sagged under the
  /// load to their compliant equilibrium; the firmware powered on and aligned there.
  /// Throws std::runtime_error when no rest pose exists (the load overpowers a servo on the pad).
  Sitl(const dynamics::Plant& plant, std::shared_ptr<const dynamics::BaseMotion> base, const SitlConfig& config);
  ~Sitl();
  Sitl(const Sitl&) = delete;
  Sitl& operator=(const Sitl&) = delete;

  /// One millisecond. False when the plant could not go on (error()).
  bool tick();
  double time_s() const { return t0_s_ + units::ms_to_s(static_cast<double>(tick_)); }
  long tick_count() const { return tick_; }
  const std::string& error() const { return error_; }
  /// The error is the processor-in-the-loop link's (QEMU stopped, or stopped answering), not
  /// the plant's.
  bool link_failed() const { return link_failed_; }

  /// Processor in the loop only (null otherwise): what the image cost so far.
  const PilStats* pil_stats() const { return pil_ ? &pil_stats_ : nullptr; }

  /// The plant at the current tick without reactions (cheap), and with them.
  const dynamics::SimSample& motion() const { return motion_; }
  dynamics::SimSample full_sample() const { return sim_->sample(true); }
  const dynamics::Simulator& simulator() const { return *sim_; }

  /// Drives one leg open loop (tuning's manual mode): from the next servo frame the firmware
  /// writes (every 20 ms, as its own output would), the leg's pulse is this angle's, whatever
  /// the controller computes. nullopt gives the leg back to the controller.
  void set_manual(int leg, std::optional<double> angle_rad);
  /// The controller's ground-test set-point (tuning): every leg tracks z_m; nullopt: the median.
  void set_setpoint_override(std::optional<double> z_m);
  /// The controller's latest output (null when off or in a brownout). In the loop (pil) only
  /// the reply's part is filled: servo_angle_rad and status; the rest is zero.
  const control::ControlOutput* controller_output() const;
  /// The fault counters: the firmware's, summed over every restart, and the drivers' bus errors.
  control::FaultCounters fault_counters() const;
  uint32_t bus_errors(int imu) const;
  const PulseSafety& safety() const { return safety_; }
  bool powered() const;  ///< false during a brownout
  bool any_servo_saturated() const;
  /// Active faults' names at this tick, for the samples file ("" when none).
  std::string active_faults() const;

 private:
  void apply_faults();
  uint32_t fault_flags() const;
  void feed_imus(firmware::lockstep::Request* request);
  void write_servo_commands();
  /// To the firmware: the host build at once, and the image when in the loop (queued).
  void send(const firmware::lockstep::Request& request);
  /// Processor in the loop: waits for the image's replies (reply_ is then its latest). False,
  /// with error() set, when the link failed; it never throws.
  bool sync();
  void power_on(uint32_t time_us);
  void power_off();

  const dynamics::Plant& plant_;
  std::shared_ptr<const dynamics::BaseMotion> base_;
  SitlConfig config_;
  std::unique_ptr<dynamics::Simulator> sim_;
  std::unique_ptr<firmware::lockstep::Target> host_;  // the host build (SITL, and PIL's reference)
  std::unique_ptr<PilLink> pil_;                      // the Cortex-M7 image under QEMU (PIL)
  std::unique_ptr<firmware::lockstep::Reply> reply_;       // the flying firmware's latest answer
  std::unique_ptr<firmware::lockstep::Reply> host_reply_;  // the host build's latest answer
  bool firmware_on_ = false;  // an application is running (controller on and powered)
  bool link_failed_ = false;
  PilStats pil_stats_;
  mutable control::ControlOutput pil_output_;
  dynamics::ImuModel imu_plate_, imu_base_;
  std::vector<bool> fault_on_;
  std::array<std::optional<double>, dynamics::kNumLegs> manual_;
  bool nan_[2] = {false, false};
  bool stuck_[2] = {false, false}, offline_[2] = {false, false}, bus_errors_on_[2] = {false, false};
  control::FaultCounters previous_;  // counters of the applications before the last restart
  uint32_t previous_bus_errors_[2] = {0, 0};
  uint32_t resets_ = 0;
  PulseSafety safety_;
  dynamics::SimSample motion_;
  double t0_s_ = 0.0;
  long tick_ = 0;
  int imu_every_ = 1;
  std::string error_;
};

}  // namespace stewie::loads
