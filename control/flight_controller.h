#pragma once
// The STEWIE flight controller: two IMUs in, three servo pulses out, every 5 ms.
//
//   top IMU --AttitudeFilter--> plate attitude --estimator--> Z_p1..3 --median--> Z_o
//   E_j = Z_o - Z_pj (signed) or |Z_o - Z_pj| (paper) --PID_j--> servo angle --> PWM pulse
//   base IMU --AttitudeFilter--> rocket attitude; plate relative to rocket = conj(q_base) q_top
//   (LevelReference::kRocket levels the plate to the base plate instead of to gravity)
//
// Faults never make it go silent: a bad sample (NaN, out of range, stuck) is not used and is
// counted, and a step without a new accepted plate sample holds the last output; when no good
// sample has come for stale_timeout that is a stale fault, and after safe_after the servos
// slew to neutral; when good data returns the PIDs restart bumplessly from where they are.
// In rocket mode the base IMU is a measurement too: a bad or stale base sample is handled the
// same way.
//
// Alignment: the attitude filters start from the accelerometers, which is right only while
// they read gravity (|a| = 1 g). After every reset the controller waits, servos slewing to
// neutral, until both accelerometers have read 1 g +- the filter's band for align_after; the
// filters then start from the mean specific force, and from the mean gyro rate as their bias
// when the gyros were at rest (their spread under rest_gyro_spread): the power-on gyro
// calibration. While the gyros move (a plate still swinging after a brownout), the window
// starts again, for up to align_rest_wait after the reset; after that the filters start with
// zero bias and learn it at the filter's ki (a time constant of kp/ki = 20 s), since an
// uncalibrated bias b tilts the estimate by b/kp (2 deg/s gives 2 deg). A reset in flight (a
// brownout under boost or in free fall) therefore waits for the parachute or the ground; on
// the pad it costs align_after.
//
// Heave: the IMUs see only the plate's attitude, so the plate's mean height (equal motion of
// the three cranks) is not measured, and the median set-point lets it walk during a sustained
// tilt until one leg runs out of travel. heave_centring bleeds the mean crank angle back to
// zero at a slow rate (it moves the three legs together, which leaves the tilt unchanged).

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
  kNotAligned = 1u << 10,  ///< waiting for both accelerometers to read 1 g before starting
  kTopImuStuck = 1u << 11,
  kBaseImuStuck = 1u << 12,
};

struct FaultCounters {
  uint32_t imu_stale[2] = {0, 0};  ///< [top, base]: steps with no fresh data beyond the timeout
  uint32_t imu_nan[2] = {0, 0};
  uint32_t imu_range[2] = {0, 0};
  uint32_t imu_stuck[2] = {0, 0};  ///< samples rejected as repeats of the last one
  uint32_t output_saturated = 0;   ///< steps where some servo command hit its travel
  uint32_t deadline_missed = 0;
  uint32_t held_steps = 0;
  uint32_t safe_steps = 0;
  uint32_t unaligned_steps = 0;    ///< steps spent waiting to align (after a reset in flight)
  uint32_t resets = 0;             ///< reset() calls: 1 at power-on, more after a brownout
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
  uint32_t align_after_us = 200000;      ///< 1 g on both accelerometers for this long to align
  float rest_gyro_spread_radps = 0.02f;  ///< gyro peak-to-peak per axis "at rest" over that window
  uint32_t align_rest_wait_us = 2000000; ///< wait this long after a reset for a window at rest
  uint32_t stuck_after_samples = 10;     ///< this many exact repeats of all six values: stuck
  float heave_centring_per_s = 0.5f;     ///< mean crank angle bled to 0 at this rate (0 = off)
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

  /// Centres the servos and initialises both attitude filters from the accelerometers when they
  /// read 1 g; otherwise the controller waits to align (kNotAligned) and starts when they do.
  /// A reset keeps the fault counters (a brownout is counted, not forgotten, when they live in
  /// retained memory; `resets` counts the calls).
  void reset(const ImuSample& top, const ImuSample& base, uint32_t now_us);

  /// One control step at time now_us (microseconds, wrapping). Never fails: problems are in
  /// the returned status and in faults().
  ControlOutput step(const ImuSample& top, const ImuSample& base, uint32_t now_us);

  const FaultCounters& faults() const { return faults_; }
  /// The attitude filter of the plate (0) or base (1) IMU: its attitude and gyro bias estimate.
  const AttitudeFilter& attitude_filter(int imu) const { return filter_[imu == 0 ? kTop : kBase]; }
  const ControllerConfig& config() const { return config_; }

  /// Ground test (the paper's tuning): every leg tracks this ball height instead of the median
  /// of the three, m in the base frame; off again with on = false.
  void set_setpoint_override(bool on, float z_m) {
    setpoint_override_ = on;
    setpoint_z_m_ = z_m;
  }

 private:
  enum Imu { kTop = 0, kBase = 1 };
  // Validates a sample and updates its filter; returns the status bits it raised and sets
  // *accepted when the sample was used.
  uint32_t ingest(Imu which, const ImuSample& s, uint32_t now_us, bool* accepted);

  // Bumpless restart of one leg's PID at `output`, from the heights in `at`.
  void restart_pid(int leg, float output, const ControlOutput& at);
  // How many times in a row this IMU has given exactly the same sample (0: it changed).
  uint32_t repeats(Imu which, const ImuSample& s);
  // True when an accelerometer sample can start a filter (finite and within 1 g +- band).
  bool reads_gravity(const ImuSample& s) const;
  // Adds a pair of samples to the alignment window; true when the window is complete.
  bool accumulate_alignment(const ImuSample& top, const ImuSample& base, uint32_t now_us);
  // Starts both filters from the window's means and the PIDs from the current output.
  void align(uint32_t now_us, ControlOutput* out);
  // True when gyro i's spread over the window is under rest_gyro_spread on every axis.
  bool gyro_at_rest(int i) const;

  ControllerConfig config_;
  AttitudeFilter filter_[2];
  Pid pid_[kNumLegs];
  FaultCounters faults_;
  uint32_t last_good_us_[2] = {0, 0};
  uint32_t last_sample_us_[2] = {0, 0};
  uint32_t last_step_us_ = 0;
  bool holding_ = false;
  bool aligned_ = false;
  bool setpoint_override_ = false;
  float setpoint_z_m_ = 0.0f;
  // The alignment window (while unaligned): since when both read 1 g, sums and gyro extremes.
  uint32_t align_since_us_ = 0;
  uint32_t reset_us_ = 0;
  uint32_t align_count_ = 0;
  Vec3 accel_sum_[2], gyro_sum_[2], gyro_min_[2], gyro_max_[2];
  uint32_t last_top_us_ = 0, last_base_us_ = 0;  // timestamps of the samples in the window
  ImuSample previous_[2];
  uint32_t repeats_[2] = {0, 0};
  ControlOutput last_;
};

}  // namespace stewie::control
