#pragma once
// The torque law of a hobby position servo, shared by every plant (Simbody's force element
// and the fast plant call the same function), and its PWM calibration.
//
//   e      = command - angle, less a dead zone of half-width (deadband + backlash) / 2
//   drive  = clamp(kp e - d w, -stall, +stall)              (what the amplifier asks for)
//   torque = drive - (stall / w0) w - friction tanh(w / w_f) (the motor's back-EMF and gears)
//
// At standstill the torque saturates at the stall torque; at full drive the available torque
// falls linearly to zero at the no-load speed w0 (the torque-speed line). A load above stall
// back-drives the servo at w = -(load - stall) w0 / stall. Nothing is clamped silently: the
// caller gets `saturated` and reports it.
//
// Beyond the gear train's end stops (|angle| > hard_stop) a stiff stop pushes back:
//   stop = -k_stop (angle - stop angle) - c_stop w,  k_stop = 100 x the position gain,
//   c_stop = k_stop x 2 ms (a contact that settles in a few milliseconds).
// Faults (ServoCondition): a limp servo (motor dead, no pulses, a stalled motor) gives no drive
// and no back-EMF, only friction and the stops; a jammed one is locked where it jammed, its
// gears carrying whatever torque holds it there (the same stiffness as a stop).

#include <cstdint>

#include "dynamics/robot.h"

namespace stewie::dynamics {

struct ServoTorque {
  double torque_Nm = 0.0;  ///< applied to the crank, about the servo axis
  bool saturated = false;  ///< the drive hit the stall torque
};

/// Speed below which Coulomb friction is smoothed (tanh), rad/s: 1 % of a degree per second
/// is far below any motion a report shows, and keeps the equations smooth for the integrators.
inline constexpr double kFrictionSmoothing_radps = 1e-2;

enum class ServoCondition : uint8_t {
  kNormal,
  kLimp,    ///< no drive: the motor is dead or gets no pulses (brownout, stall fault)
  kJammed,  ///< the output is locked at jam_angle_rad
};

struct ServoState {
  ServoCondition condition = ServoCondition::kNormal;
  double jam_angle_rad = 0.0;
};
const char* condition_name(ServoCondition c);

/// The servo's torque for a command, its angle and its speed (rad, rad, rad/s). Cost: a few
/// flops and one tanh when friction is set.
ServoTorque servo_torque(const ServoSpec& servo, double command_rad, double angle_rad, double rate_radps);
/// The same for a servo in a given condition.
ServoTorque servo_torque(const ServoSpec& servo, const ServoState& state, double command_rad, double angle_rad,
                         double rate_radps);
/// The stiffness of the end stops and of a jam, N m/rad, and their damping, N m s/rad.
double stop_stiffness_Nm_per_rad(const ServoSpec& servo);
double stop_damping_Nms_per_rad(const ServoSpec& servo);

/// The angle a pulse commands on one leg (through the leg's PWM direction), rad. Pulses
/// beyond [min, max] are held at the servo's end pulses, as its decoder does.
double command_from_pulse_us(const ServoSpec& servo, const Leg& leg, double pulse_us);
/// The pulse that commands an angle (inverse of the above within the pulse range), us.
double pulse_from_command_rad(const ServoSpec& servo, const Leg& leg, double angle_rad);

}  // namespace stewie::dynamics
