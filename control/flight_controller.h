#pragma once
// The STEWIE flight controller: two IMUs in, three servo pulses out, every 5 ms.
//
//   top IMU --AttitudeFilter--> plate attitude --estimator--> Z_p1..3 --median--> Z_o
//   E_j = Z_o - Z_pj (signed) or |Z_o - Z_pj| (paper) --PID_j--> servo angle --> PWM pulse
//   base IMU --AttitudeFilter--> rocket attitude; plate relative to rocket = conj(q_base) q_top
//   (LevelReference::kRocket levels the plate to the base plate instead of to gravity)
//
// Faults never make it go silent: a bad sample (NaN, out of range) is not used and is
// counted, and a step without a new accepted plate sample holds the last output; when no good
// sample has come for stale_timeout that is a stale fault, and after safe_after the servos
// slew to neutral; when good data returns the PIDs restart bumplessly from where they are.

#include "control/attitude_filter.h"
#include "control/estimator.h"
#include "control/pid.h"
#include "control/servo_output.h"

namespace stewie::control {

enum class ErrorMode : uint8_t {
  kPaper,   ///< E = |Z_o - Z_p| as printed: the sign of the error is lost (docs/controller.md)
  kSigned,  ///< E = Z_o - Z_p: a low leg is raised, a high leg lowered
};

/// What "level" means.
enum class LevelReference : uint8_t {
  kGravity,  ///< the plate is held level to the ground (the paper's goal): top-IMU attitude
  kRocket,   ///< the plate is held parallel to the base plate: top relative to base IMU
};

/// Status bits of one step (ControlOutput::status).
enum StatusBit : uint32_t {
  kStatusOk = 0,
  kTopImuStale = 1u << 0,
  kTopImuNan = 1u << 1,
  kTopImuRange = 1u << 2,
  kBaseImuStale = 1u << 3,
  kBaseImuNan = 1u << 4,
  kBaseImuRange = 1u << 5,
  kOutputSaturated = 1u << 6,
  kDeadlineMissed = 1u << 7,
  kHoldingOutput = 1u << 8,
  kSafeMode = 1u << 9,
};

struct FaultCounters {
  uint32_t imu_stale[2] = {0, 0};  ///< [top, base]: steps with no fresh data beyond the timeout
  uint32_t imu_nan[2] = {0, 0};
  uint32_t imu_range[2] = {0, 0};
  uint32_t output_saturated = 0;   ///< steps where some servo command hit its travel
  uint32_t deadline_missed = 0;
  uint32_t held_steps = 0;
  uint32_t safe_steps = 0;
  uint32_t steps = 0;
};

/// One IMU sample in SI units, body frame of that IMU.
struct ImuSample {
  Vec3 gyro_radps;
  Vec3 accel_mps2;  ///< specific force (reads +1 g up at rest)
  uint32_t timestamp_us = 0;
  bool fresh = false;  ///< a new reading arrived since the last step
};

struct ControllerConfig {
  EstimatorGeometry geometry;
  PidGains pid[kNumLegs];
  ServoCalibration servo[kNumLegs];
  ErrorMode error_mode = ErrorMode::kSigned;
  LevelReference reference = LevelReference::kGravity;
  AttitudeFilterConfig filter;
  float period_s = 0.005f;                ///< 200 Hz
  uint32_t stale_timeout_us = 20000;      ///< 4 periods without fresh top-IMU data
  uint32_t safe_after_us = 250000;        ///< then, after this, slew to neutral
  float safe_slew_radps = 1.0f;
  float gyro_range_radps = 34.9f;         ///< MPU6050 at +-2000 deg/s
  float accel_range_mps2 = 156.9f;        ///< MPU6050 at +-16 g
};

struct ControlOutput {
  float servo_angle_rad[kNumLegs] = {0, 0, 0};
  ServoPulse pulse[kNumLegs];
  float ball_z_m[kNumLegs] = {0, 0, 0};  ///< Z_p
  float setpoint_z_m = 0.0f;             ///< Z_o
  Euler plate;                           ///< top-plate attitude estimate (to gravity)
  Euler base;                            ///< base (rocket) attitude estimate (to gravity)
  Euler plate_in_base;                   ///< top plate relative to the base plate
  uint32_t status = kStatusOk;
};

class FlightController {
 public:
  explicit FlightController(const ControllerConfig& config);

  /// Initialises both attitude filters from the accelerometers and centres the servos.
  void reset(const ImuSample& top, const ImuSample& base, uint32_t now_us);

  /// One control step at time now_us (microseconds, wrapping). Never fails: problems are in
  /// the returned status and in faults().
  ControlOutput step(const ImuSample& top, const ImuSample& base, uint32_t now_us);

  const FaultCounters& faults() const { return faults_; }
  const ControllerConfig& config() const { return config_; }

 private:
  enum Imu { kTop = 0, kBase = 1 };
  // Validates a sample and updates its filter; returns the status bits it raised and sets
  // *accepted when the sample was used.
  uint32_t ingest(Imu which, const ImuSample& s, uint32_t now_us, bool* accepted);

  // Bumpless restart of one leg's PID at `output`, from the heights in `at`.
  void restart_pid(int leg, float output, const ControlOutput& at);

  ControllerConfig config_;
  AttitudeFilter filter_[2];
  Pid pid_[kNumLegs];
  FaultCounters faults_;
  uint32_t last_good_us_[2] = {0, 0};
  uint32_t last_sample_us_[2] = {0, 0};
  uint32_t last_step_us_ = 0;
  bool holding_ = false;
  ControlOutput last_;
};

}  // namespace stewie::control
