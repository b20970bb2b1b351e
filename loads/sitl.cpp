#include "loads/sitl.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "dynamics/equilibrium.h"
#include "dynamics/servo_model.h"
#include "firmware/app/flight_app.h"
#include "firmware/backends/host/sim_hal.h"

namespace stewie::loads {
using Eigen::Vector3d;
using dynamics::ServoCondition;

namespace {
struct FaultName {
  const char* name;
  FaultKind kind;
  int target;
};
constexpr FaultName kFaultNames[] = {
    {"imu_plate_nan", FaultKind::kImuNan, 0},         {"imu_base_nan", FaultKind::kImuNan, 1},
    {"imu_plate_stuck", FaultKind::kImuStuck, 0},     {"imu_base_stuck", FaultKind::kImuStuck, 1},
    {"imu_plate_dropout", FaultKind::kImuDropout, 0}, {"imu_base_dropout", FaultKind::kImuDropout, 1},
    {"imu_plate_bus_errors", FaultKind::kImuBusErrors, 0}, {"imu_base_bus_errors", FaultKind::kImuBusErrors, 1},
    {"servo_stall", FaultKind::kServoStall, -1},      {"servo_jam", FaultKind::kServoJam, -1},
    {"brownout", FaultKind::kBrownout, -1},
};

control::Vec3 to_vec3(const Vector3d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}
uint8_t imu_address(int which) { return which == 0 ? firmware::kMpuAddressLow : firmware::kMpuAddressHigh; }

void add(control::FaultCounters& a, const control::FaultCounters& b) {
  for (int i = 0; i < 2; ++i) {
    a.imu_stale[i] += b.imu_stale[i];
    a.imu_nan[i] += b.imu_nan[i];
    a.imu_range[i] += b.imu_range[i];
    a.imu_stuck[i] += b.imu_stuck[i];
  }
  a.output_saturated += b.output_saturated;
  a.deadline_missed += b.deadline_missed;
  a.held_steps += b.held_steps;
  a.safe_steps += b.safe_steps;
  a.unaligned_steps += b.unaligned_steps;
  a.resets += b.resets;
  a.steps += b.steps;
}
}  // namespace

std::string FaultSpec::kind_name() const {
  for (const FaultName& f : kFaultNames) {
    if (f.kind == kind && (f.target < 0 || f.target == target)) return f.name;
  }
  return "?";
}

std::string FaultSpec::describe() const {
  std::string s = kind_name();
  if (kind == FaultKind::kServoStall || kind == FaultKind::kServoJam) s += fmt::format(" on leg{}", target + 1);
  s += fmt::format(" at {:g} s", at_s);
  s += std::isfinite(duration_s) ? fmt::format(" for {:g} s", duration_s) : std::string(" to the end");
  return s;
}

bool parse_fault_kind(const std::string& name, FaultKind* kind, int* target) {
  for (const FaultName& f : kFaultNames) {
    if (name == f.name) {
      *kind = f.kind;
      if (f.target >= 0) *target = f.target;
      return true;
    }
  }
  return false;
}

const char* fault_kind_names() {
  return "imu_plate_nan, imu_base_nan, imu_plate_stuck, imu_base_stuck, imu_plate_dropout, imu_base_dropout, "
         "imu_plate_bus_errors, imu_base_bus_errors, servo_stall, servo_jam, brownout";
}

Sitl::Sitl(const dynamics::Plant& plant, std::shared_ptr<const dynamics::BaseMotion> base, const SitlConfig& config)
    : plant_(plant),
      base_(std::move(base)),
      config_(config),
      tap_(std::make_unique<firmware::ImuTap>(firmware::ImuTap{&Sitl::tap, this})),
      imu_plate_(plant.robot().imu_plate, 2 * config.seed),
      imu_base_(plant.robot().imu_base, 2 * config.seed + 1),
      fault_on_(config.faults.size(), false) {
  const dynamics::Robot& robot = plant.robot();
  t0_s_ = base_->start_s();
  // At rest on the pad: the servos at home, sagged to where their loops carry the load.
  const dynamics::MovingMasses masses = dynamics::MovingMasses::of(robot, config.payload);
  const dynamics::EquilibriumResult eq = dynamics::solve_compliant_equilibrium(
      plant.kinematics(), masses, Vector3d::Zero(), -base_->at(t0_s_).f_B_mps2, Vector3d::Zero());
  if (!eq.ok) throw std::runtime_error("no rest pose at the start of the flight: " + eq.why);
  dynamics::SimSetup setup;
  setup.payload = config.payload;
  setup.base = base_;
  setup.initial = eq.config;
  setup.t0_s = t0_s_;
  setup.relative_tolerance = config.relative_tolerance;
  setup.angle_tolerance_rad = config.angle_tolerance_rad;
  sim_ = plant.simulator(config.plant, setup);
  motion_ = sim_->sample(false);
  imu_every_ = std::max(1, static_cast<int>(std::lround(1000.0 / robot.imu_plate.sample_hz)));
  hal_ = std::make_unique<firmware::SimHal>();
  feed_imus();
  apply_faults();
  if (config_.controller_on && powered()) {
    app_ = std::make_unique<firmware::FlightApp>(*hal_, config_.controller);
    app_->set_imu_tap(tap_.get());
    hal_->set_time_us(0);
    app_->start();
  }
}

Sitl::~Sitl() = default;

void Sitl::tap(void* context, control::ImuSample* top, control::ImuSample* base) {
  auto* self = static_cast<Sitl*>(context);
  control::ImuSample* s[2] = {top, base};
  for (int i = 0; i < 2; ++i) {
    if (self->nan_[i] && s[i]->fresh) s[i]->gyro_radps.x = s[i]->accel_mps2.z = std::nanf("");
  }
}

bool Sitl::powered() const {
  for (std::size_t i = 0; i < config_.faults.size(); ++i) {
    if (fault_on_[i] && config_.faults[i].kind == FaultKind::kBrownout) return false;
  }
  return true;
}

void Sitl::apply_faults() {
  const double t = time_s();
  bool changed = false;
  const bool was_powered = powered();
  for (std::size_t i = 0; i < config_.faults.size(); ++i) {
    const FaultSpec& f = config_.faults[i];
    const bool on = t >= f.at_s - 1e-9 && t < f.at_s + f.duration_s - 1e-9;
    if (on == fault_on_[i]) continue;
    fault_on_[i] = on;
    changed = true;
    switch (f.kind) {
      case FaultKind::kImuNan: nan_[f.target] = on; break;
      case FaultKind::kImuStuck: hal_->set_imu_stuck(imu_address(f.target), on); break;
      case FaultKind::kImuDropout: hal_->set_imu_offline(imu_address(f.target), on); break;
      case FaultKind::kImuBusErrors: hal_->set_imu_bus_errors(imu_address(f.target), on); break;
      case FaultKind::kServoStall:
      case FaultKind::kServoJam:
      case FaultKind::kBrownout: break;  // below
    }
  }
  if (!changed) return;
  const bool now_powered = powered();
  if (was_powered && !now_powered && app_) {
    // Power lost: the application's RAM is gone; its counters are kept here (as a flight log
    // on the SD card would have them).
    add(previous_, app_->controller().faults());
    for (int i = 0; i < 2; ++i) previous_bus_errors_[i] += app_->imu_bus_errors(i);
    app_.reset();
  }
  if (!was_powered && now_powered && config_.controller_on) {
    app_ = std::make_unique<firmware::FlightApp>(*hal_, config_.controller);
    app_->set_imu_tap(tap_.get());
    hal_->set_time_us(static_cast<uint32_t>(std::lround((t - t0_s_) * 1e6)));
    app_->start();
  }
  // Each servo's condition: jammed over limp (stalled, or unpowered) over normal.
  for (int leg = 0; leg < dynamics::kNumLegs; ++leg) {
    ServoCondition c = now_powered ? ServoCondition::kNormal : ServoCondition::kLimp;
    for (std::size_t i = 0; i < config_.faults.size(); ++i) {
      const FaultSpec& f = config_.faults[i];
      if (!fault_on_[i] || f.target != leg) continue;
      if (f.kind == FaultKind::kServoJam) c = ServoCondition::kJammed;
      else if (f.kind == FaultKind::kServoStall && c != ServoCondition::kJammed) c = ServoCondition::kLimp;
    }
    if (sim_->servo_state(leg).condition != c) sim_->set_servo_condition(leg, c);
  }
}

void Sitl::feed_imus() {
  const dynamics::Robot& robot = plant_.robot();
  const dynamics::ImuModel::Reading p =
      imu_plate_.sample(motion_.angular_velocity_P(), motion_.specific_force_P(robot.imu_plate.p_mount_m));
  hal_->set_imu(firmware::kMpuAddressLow, to_vec3(p.gyro_radps), to_vec3(p.accel_mps2));
  const dynamics::BaseState& b = motion_.base;
  const Vector3d& r = robot.imu_base.p_mount_m;
  const Vector3d f = b.f_B_mps2 + b.wdot_B_radps2.cross(r) + b.w_B_radps.cross(b.w_B_radps.cross(r));
  const dynamics::ImuModel::Reading q = imu_base_.sample(b.w_B_radps, f);
  hal_->set_imu(firmware::kMpuAddressHigh, to_vec3(q.gyro_radps), to_vec3(q.accel_mps2));
}

void Sitl::write_servo_commands() {
  const dynamics::Robot& robot = plant_.robot();
  Vector3d command = sim_->sample(false).command_rad;
  for (int j = 0; j < dynamics::kNumLegs; ++j) {
    if (manual_[j]) {
      command[j] = *manual_[j];
    } else if (!config_.controller_on) {
      command[j] = 0.0;  // the home pulse
    } else if (app_) {
      const double pulse_us = static_cast<double>(hal_->pulse_ticks(static_cast<uint8_t>(j))) * config_.controller.servo[j].tick_us;
      ++safety_.pulses_written;
      if (pulse_us < robot.servo.pwm_min_us - 1e-6 || pulse_us > robot.servo.pwm_max_us + 1e-6) ++safety_.pulses_out_of_range;
      if (!std::isfinite(app_->output().servo_angle_rad[j])) ++safety_.non_finite_commands;
      command[j] = dynamics::command_from_pulse_us(robot.servo, robot.legs[j], pulse_us);
    }
    // In a brownout no pulse comes: the servo keeps its last command but is limp (apply_faults).
  }
  sim_->set_command(command);
}

bool Sitl::tick() {
  if (!error_.empty()) return false;
  ++tick_;
  const double t = time_s();
  apply_faults();
  if (!sim_->advance_to(t)) {
    error_ = sim_->error();
    return false;
  }
  motion_ = sim_->sample(false);
  if (app_ && tick_ % imu_every_ == 0) feed_imus();
  if (app_) {
    hal_->set_time_us(static_cast<uint32_t>(std::lround((t - t0_s_) * 1e6)));
    firmware::run_tasks_for_tick(*app_, static_cast<uint32_t>(tick_));
  }
  if (tick_ % (firmware::kServoPeriodUs / 1000) == 0) write_servo_commands();
  return true;
}

void Sitl::set_manual(int leg, std::optional<double> angle_rad) { manual_[leg] = angle_rad; }

void Sitl::set_setpoint_override(std::optional<double> z_m) {
  if (app_) app_->set_setpoint_override(z_m.has_value(), static_cast<float>(z_m.value_or(0.0)));
}

const control::ControlOutput* Sitl::controller_output() const { return app_ ? &app_->output() : nullptr; }

control::FaultCounters Sitl::fault_counters() const {
  control::FaultCounters c = previous_;
  if (app_) add(c, app_->controller().faults());
  return c;
}

uint32_t Sitl::bus_errors(int imu) const { return previous_bus_errors_[imu] + (app_ ? app_->imu_bus_errors(imu) : 0u); }

bool Sitl::any_servo_saturated() const {
  return motion_.saturated[0] || motion_.saturated[1] || motion_.saturated[2];
}

std::string Sitl::active_faults() const {
  std::string s;
  for (std::size_t i = 0; i < config_.faults.size(); ++i) {
    if (!fault_on_[i]) continue;
    if (!s.empty()) s += " ";
    s += config_.faults[i].kind_name();
    if (config_.faults[i].kind == FaultKind::kServoStall || config_.faults[i].kind == FaultKind::kServoJam) {
      s += fmt::format("@leg{}", config_.faults[i].target + 1);
    }
  }
  return s;
}

}  // namespace stewie::loads
