#include "loads/loop/sitl.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "dynamics/equilibrium.h"
#include "dynamics/servo_model.h"
#include "firmware/app/flight_app.h"
#include "firmware/app/mpu6050.h"
#include "firmware/backends/lockstep/lockstep.h"
#include "loads/loop/pil.h"

namespace stewie::loads {
using Eigen::Vector3d;
using dynamics::ServoCondition;
namespace lockstep = firmware::lockstep;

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
      host_(std::make_unique<lockstep::Target>()),
      reply_(std::make_unique<lockstep::Reply>()),
      host_reply_(std::make_unique<lockstep::Reply>()),
      imu_plate_(plant.robot().imu_plate, 2 * config.seed),
      imu_base_(plant.robot().imu_base, 2 * config.seed + 1),
      fault_on_(config.faults.size(), false) {
  const dynamics::Robot& robot = plant.robot();
  if (config.pil && !config.controller_on) {
    throw std::runtime_error("controller: pil runs the firmware's image, and with the controller off there is none to run");
  }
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
  host_->configure(config_.controller);
  if (config_.pil) pil_ = std::make_unique<PilLink>(config_.pil_image_controller.value_or(config_.controller));  // throws with what to do
  // The IMUs' first samples (before any fault: a sensor stuck from the start holds them), then
  // the faults active from the start, then power.
  lockstep::Request first;
  first.kind = lockstep::kTick;  // unpowered: the registers only
  feed_imus(&first);
  send(first);
  apply_faults();
  if (config_.controller_on && powered()) power_on(0);
  if (!sync()) throw std::runtime_error(error_);
}

Sitl::~Sitl() = default;

void Sitl::send(const lockstep::Request& request) {
  host_->handle(request, host_reply_.get());
  if (pil_) {
    pil_->send(request);
  } else {
    *reply_ = *host_reply_;
  }
}

bool Sitl::sync() {
  if (!pil_) return true;
  if (!error_.empty()) return false;
  if (pil_->pending() == 0) return true;
  const double wait0 = pil_->wall_s();
  try {
    // Each reply's control step cost, at the tick of the request it answers.
    *reply_ = pil_->drain([&](const lockstep::Reply& r) {
      if (r.control_steps == 0) return;
      ++pil_stats_.control_steps;
      pil_stats_.instructions_sum += r.control_instructions;
      if (r.control_instructions > pil_stats_.instructions_max) {
        pil_stats_.instructions_max = r.control_instructions;
        pil_stats_.instructions_max_at_s = t0_s_ + units::ms_to_s(static_cast<double>(r.tick_ms));
      }
      pil_stats_.tick_instructions_max = std::max(pil_stats_.tick_instructions_max, r.tick_instructions);
    });
  } catch (const std::exception& e) {
    error_ = e.what();
    link_failed_ = true;
    return false;
  }
  pil_stats_.wall_s += pil_->wall_s() - wait0;
  return true;
}

void Sitl::power_on(uint32_t time_us) {
  lockstep::Request r;
  r.kind = lockstep::kPowerOn;
  r.time_us = time_us;
  r.flags = fault_flags();
  send(r);
  firmware_on_ = true;
}

void Sitl::power_off() {
  // Power lost: the application's RAM is gone; its counters are kept here (as a flight log on
  // the SD card would have them). The reply to kPowerOff carries them.
  lockstep::Request r;
  r.kind = lockstep::kPowerOff;
  r.flags = fault_flags();
  send(r);
  if (!sync()) return;
  add(previous_, reply_->counters);
  for (int i = 0; i < 2; ++i) previous_bus_errors_[i] += reply_->bus_errors[i];
  firmware_on_ = false;
}

uint32_t Sitl::fault_flags() const {
  uint32_t f = 0;
  if (offline_[0]) f |= lockstep::kOffline0;
  if (offline_[1]) f |= lockstep::kOffline1;
  if (stuck_[0]) f |= lockstep::kStuck0;
  if (stuck_[1]) f |= lockstep::kStuck1;
  if (bus_errors_on_[0]) f |= lockstep::kBusErrors0;
  if (bus_errors_on_[1]) f |= lockstep::kBusErrors1;
  if (nan_[0]) f |= lockstep::kNan0;
  if (nan_[1]) f |= lockstep::kNan1;
  return f;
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
      case FaultKind::kImuStuck: stuck_[f.target] = on; break;
      case FaultKind::kImuDropout: offline_[f.target] = on; break;
      case FaultKind::kImuBusErrors: bus_errors_on_[f.target] = on; break;
      case FaultKind::kServoStall:
      case FaultKind::kServoJam:
      case FaultKind::kBrownout: break;  // below
    }
  }
  if (!changed) return;
  const bool now_powered = powered();
  if (was_powered && !now_powered && firmware_on_) power_off();
  if (!was_powered && now_powered && config_.controller_on && tick_ > 0) {
    power_on(static_cast<uint32_t>(std::lround(units::s_to_us(t - t0_s_))));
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

void Sitl::feed_imus(lockstep::Request* request) {
  const dynamics::Robot& robot = plant_.robot();
  const dynamics::ImuModel::Reading p =
      imu_plate_.sample(motion_.angular_velocity_P(), motion_.specific_force_P(robot.imu_plate.p_mount_m));
  firmware::encode_mpu6050(to_vec3(p.gyro_radps), to_vec3(p.accel_mps2), request->registers[0]);
  const dynamics::BaseState& b = motion_.base;
  const Vector3d& r = robot.imu_base.p_mount_m;
  const Vector3d f = b.f_B_mps2 + b.wdot_B_radps2.cross(r) + b.w_B_radps.cross(b.w_B_radps.cross(r));
  const dynamics::ImuModel::Reading q = imu_base_.sample(b.w_B_radps, f);
  firmware::encode_mpu6050(to_vec3(q.gyro_radps), to_vec3(q.accel_mps2), request->registers[1]);
  request->flags |= lockstep::kNewImu0 | lockstep::kNewImu1;
}

void Sitl::write_servo_commands() {
  const dynamics::Robot& robot = plant_.robot();
  Vector3d command = sim_->sample(false).command_rad;
  if (firmware_on_ && pil_) {
    if (!sync()) return;
    ++pil_stats_.frames_compared;
    bool same = true;
    for (int j = 0; j < dynamics::kNumLegs; ++j) same = same && reply_->pulse_ticks[j] == host_reply_->pulse_ticks[j];
    if (!same) {
      ++pil_stats_.frames_differing;
      if (pil_stats_.first_difference_s < 0) pil_stats_.first_difference_s = time_s();
    }
  }
  for (int j = 0; j < dynamics::kNumLegs; ++j) {
    if (manual_[j]) {
      command[j] = *manual_[j];
    } else if (!config_.controller_on) {
      command[j] = 0.0;  // the home pulse
    } else if (firmware_on_) {
      const double pulse_us = static_cast<double>(reply_->pulse_ticks[j]) * config_.controller.servo[j].tick_us;
      ++safety_.pulses_written;
      if (pulse_us < robot.servo.pwm_min_us - 1e-6 || pulse_us > robot.servo.pwm_max_us + 1e-6) ++safety_.pulses_out_of_range;
      if (!std::isfinite(reply_->servo_angle_rad[j])) ++safety_.non_finite_commands;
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
  try {
    apply_faults();
    if (!error_.empty()) return false;
    if (!sim_->advance_to(t)) {
      error_ = sim_->error();
      return false;
    }
    motion_ = sim_->sample(false);
    if (firmware_on_) {
      lockstep::Request r;
      r.kind = lockstep::kTick;
      r.tick_ms = static_cast<uint32_t>(tick_);
      r.time_us = static_cast<uint32_t>(std::lround(units::s_to_us(t - t0_s_)));
      r.flags = fault_flags();
      if (tick_ % imu_every_ == 0) feed_imus(&r);
      send(r);
    }
    if (tick_ % (firmware::kServoPeriodUs / 1000) == 0) write_servo_commands();
  } catch (const std::exception& e) {  // the link to the processor in the loop failed
    error_ = e.what();
    link_failed_ = true;
  }
  return error_.empty();
}

void Sitl::set_manual(int leg, std::optional<double> angle_rad) { manual_[leg] = angle_rad; }

void Sitl::set_setpoint_override(std::optional<double> z_m) {
  if (!firmware_on_) return;
  lockstep::Request r;
  r.kind = lockstep::kSetpoint;
  r.flags = z_m ? lockstep::kSetpointOn : 0u;
  r.value_m = static_cast<float>(z_m.value_or(0.0));
  send(r);
}

const control::ControlOutput* Sitl::controller_output() const {
  if (!firmware_on_) return nullptr;
  if (!pil_) return &host_->app()->output();
  // In the loop only the reply's part of the output comes back: the angles and the status.
  const_cast<Sitl*>(this)->sync();  // on a failure: the last output received
  for (int j = 0; j < dynamics::kNumLegs; ++j) pil_output_.servo_angle_rad[j] = reply_->servo_angle_rad[j];
  pil_output_.status = reply_->status;
  return &pil_output_;
}

control::FaultCounters Sitl::fault_counters() const {
  const_cast<Sitl*>(this)->sync();
  control::FaultCounters c = previous_;
  if (firmware_on_) add(c, reply_->counters);
  return c;
}

uint32_t Sitl::bus_errors(int imu) const {
  const_cast<Sitl*>(this)->sync();
  return previous_bus_errors_[imu] + (firmware_on_ ? reply_->bus_errors[imu] : 0u);
}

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
