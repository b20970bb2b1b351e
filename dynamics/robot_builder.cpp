#include "dynamics/robot_builder.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "geometry/units.h"

namespace stewie::dynamics {
namespace {
using Eigen::Vector3d;

// ASSUMPTION: an analog micro servo reaches its stall torque at about 5 deg of position error
// (its proportional band; SG-90 class servos hold within a degree or two when lightly loaded
// and give full torque a few degrees off). Gain = stall / 5 deg: 2.8 N m/rad for the SG-90.
constexpr double kProportionalBand_rad = units::deg_to_rad(5.0);
// ASSUMPTION: the motor's mechanical time constant, J / (back-EMF damping), is about 5 ms for
// a micro DC gear motor. Both J and the damping scale with the gear ratio squared, so the
// reflected inertia is (stall / no-load speed) x 5 ms: 1.2e-4 kg m^2 for the SG-90, some 100
// times the crank's own inertia about its axis.
constexpr double kMotorTimeConstant_s = 0.005;
// ASSUMPTION: the gear train's strength (the output torque at which a gear strips or a tooth
// breaks) is twice the servo's stall torque. Basis: a gear train must carry its own motor's
// stall torque indefinitely (a stalled servo does it every time it meets a stop), so its
// strength is above stall; nylon spur gears of SG-90 class servos are sized close to that, and
// hobby strip tests report strip torques of roughly 1.5-3 x stall for nylon trains (metal
// trains more). No strength is published for the SG-90's nylon gears: replace by a measured
// strip torque (servo.gear_strength_Nm) when there is one. 0.49 N m for the SG-90.
constexpr double kGearStrengthPerStall = 2.0;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}
}  // namespace

double default_position_gain_Nm_per_rad(double stall_torque_Nm) { return stall_torque_Nm / kProportionalBand_rad; }

double default_rotor_inertia_kgm2(double stall_torque_Nm, double no_load_speed_radps) {
  return stall_torque_Nm / no_load_speed_radps * kMotorTimeConstant_s;
}

double default_gear_strength_Nm(double stall_torque_Nm) { return kGearStrengthPerStall * stall_torque_Nm; }

double default_hard_stop_rad(double pwm_range_rad) { return 0.5 * pwm_range_rad + units::deg_to_rad(5.0); }

ServoSpec sg90_servo() {
  ServoSpec s;
  s.model = "SG-90";
  s.stall_torque_Nm = units::kgcm_to_Nm(2.5);
  s.no_load_speed_radps = units::deg_to_rad(60.0) / 0.1;
  s.min_angle_rad = units::deg_to_rad(-30.0);
  s.max_angle_rad = units::deg_to_rad(30.0);
  s.pwm_min_us = 500.0;
  s.pwm_neutral_us = 1450.0;
  s.pwm_max_us = 2400.0;
  s.pwm_range_rad = units::kPi;
  s.mass_kg = 0.009;
  s.position_gain_Nm_per_rad = default_position_gain_Nm_per_rad(s.stall_torque_Nm);
  s.damping_Nms_per_rad = 0.0;
  s.deadband_us = kDefaultDeadband_us;
  s.rotor_inertia_kgm2 = default_rotor_inertia_kgm2(s.stall_torque_Nm, s.no_load_speed_radps);
  s.gear_strength_Nm = default_gear_strength_Nm(s.stall_torque_Nm);
  s.frame_hz = kDefaultFrame_hz;
  s.hard_stop_rad = default_hard_stop_rad(s.pwm_range_rad);
  return s;
}

RobotBuilder::RobotBuilder(std::string name) {
  robot_.name = std::move(name);
  robot_.imu_plate = robot_.imu_base = mpu6050_spec();
}

RobotBuilder::RobotBuilder(const Robot& robot) : robot_(robot), layout_(robot.layout), has_servo_(true) {
  for (int i = 0; i < kNumLegs; ++i) direction_[i] = robot.legs[i].pwm_direction;
}

RobotBuilder& RobotBuilder::source_file(std::string path) {
  robot_.source_file = std::move(path);
  return *this;
}
RobotBuilder& RobotBuilder::layout(const RadialLayout& layout) {
  layout_ = layout;
  return *this;
}
RobotBuilder& RobotBuilder::servo(const ServoSpec& servo) {
  robot_.servo = servo;
  // A servo built in C++ without a gear strength takes the default (robot files always give one).
  if (!(robot_.servo.gear_strength_Nm > 0.0)) robot_.servo.gear_strength_Nm = default_gear_strength_Nm(servo.stall_torque_Nm);
  has_servo_ = true;
  return *this;
}
RobotBuilder& RobotBuilder::pwm_direction(const std::array<double, kNumLegs>& direction) {
  direction_ = direction;
  return *this;
}
RobotBuilder& RobotBuilder::capacity_basis(Robot::CapacityBasis basis, bool includes_factor_of_safety) {
  robot_.capacity_basis = basis;
  robot_.capacity_includes_factor_of_safety = includes_factor_of_safety;
  return *this;
}
RobotBuilder& RobotBuilder::capacity_N(double capacity) {
  robot_.capacity_N = capacity;
  return *this;
}
RobotBuilder& RobotBuilder::imus(const ImuSpec& plate, const ImuSpec& base) {
  robot_.imu_plate = plate;
  robot_.imu_base = base;
  return *this;
}

RobotBuilder& RobotBuilder::structure(const Structure& structure) {
  robot_.structure = structure;
  return *this;
}
RobotBuilder& RobotBuilder::servo_shaft(const std::optional<ServoShaft>& shaft) {
  robot_.servo_shaft = shaft;
  return *this;
}
RobotBuilder& RobotBuilder::allowables(const JointAllowables& allowables) {
  robot_.allowables = allowables;
  return *this;
}
RobotBuilder& RobotBuilder::ground_to_base_m(double height) {
  robot_.ground_to_base_m = height;
  return *this;
}
RobotBuilder& RobotBuilder::body(BodyKind which, geometry::Body body) {
  switch (which) {
    case BodyKind::kBase: body.name = "base", robot_.base = std::move(body); break;
    case BodyKind::kPlate: body.name = "plate", robot_.plate = std::move(body); break;
    case BodyKind::kCrank: body.name = "crank", robot_.crank = std::move(body); break;
    case BodyKind::kRod: body.name = "rod", robot_.rod = std::move(body); break;
  }
  return *this;
}
RobotBuilder& RobotBuilder::clearance_ignore(std::vector<std::string> pairs) {
  robot_.clearance_ignore = std::move(pairs);
  return *this;
}
RobotBuilder& RobotBuilder::note(std::string note) {
  robot_.notes.push_back(std::move(note));
  return *this;
}

Robot RobotBuilder::build() const {
  Robot r = robot_;
  const std::string who = r.name.empty() ? "robot" : "robot '" + r.name + "'";
  require(layout_.has_value(), who + ": no layout was given");
  require(has_servo_, who + ": no servo was given");
  const RadialLayout& l = *layout_;
  require(l.crank_length_m > 0.0 && l.rod_length_m > 0.0, who + ": crank and rod lengths must be positive");
  require(l.servo_axis_radius_m >= 0.0 && l.ball_radius_m >= 0.0, who + ": radii must not be negative");
  const ServoSpec& s = r.servo;
  require(s.stall_torque_Nm > 0.0 && s.no_load_speed_radps > 0.0, who + ": servo stall torque and speed must be positive");
  require(s.min_angle_rad < s.max_angle_rad, who + ": servo travel must have min < max");
  require(s.pwm_min_us < s.pwm_neutral_us && s.pwm_neutral_us < s.pwm_max_us, who + ": servo pulses must have min < neutral < max");
  require(s.pwm_range_rad > 0.0, who + ": the servo's pulse range must sweep a positive angle");
  require(s.position_gain_Nm_per_rad > 0.0, who + ": the servo's position gain must be positive");
  require(s.damping_Nms_per_rad >= 0.0 && s.deadband_us >= 0.0 && s.rotor_inertia_kgm2 >= 0.0 &&
              s.backlash_rad >= 0.0 && s.friction_Nm >= 0.0,
          who + ": servo damping, deadband, rotor inertia, backlash and friction must not be negative");
  require(s.frame_hz > 0.0, who + ": the servo frame rate must be positive");
  require(s.hard_stop_rad >= 0.0, who + ": the servo's end stops must not be negative (0: none)");
  require(!r.capacity_N || *r.capacity_N > 0.0, who + ": the rated capacity must be positive (or none at all)");
  for (const double d : direction_) require(d == 1.0 || d == -1.0, who + ": a PWM direction is +1 or -1");
  const Structure& st = r.structure;
  if (st.links) {
    for (const auto& [beam, name] : {std::pair{&st.crank, "crank"}, std::pair{&st.rod, "rod"}}) {
      require(beam->has_value(), fmt::format("{}: with compliant links the {} needs a beam section", who, name));
      const LinkBeam& b = **beam;
      require(b.section.area_m2 > 0 && b.section.Iy_m4 > 0 && b.section.Iz_m4 > 0 && b.section.J_m4 > 0 &&
                  b.youngs_Pa > 0 && b.shear_Pa > 0,
              fmt::format("{}: the {}'s beam needs a positive section and elastic moduli", who, name));
    }
  }
  if (st.joints) {
    require(st.servo_shaft.translational_N_per_m > 0 && st.servo_shaft.rotational_Nm_per_rad > 0 &&
                st.elbow.translational_N_per_m > 0 && st.elbow.rotational_Nm_per_rad > 0 && st.ball.translational_N_per_m > 0,
            who + ": with compliant joints every joint stiffness must be positive");
  }
  require(st.damping_ratio >= 0.0 && st.damping_ratio < 1.0, who + ": the structural damping ratio must be in [0, 1)");
  require(!r.plate.parts.empty() && !r.crank.parts.empty() && !r.rod.parts.empty(),
          who + ": the plate, crank and rod bodies each need at least one part");
  for (const geometry::Body* b : {&r.plate, &r.crank, &r.rod}) {
    require(geometry::body_mass_properties(*b).mass_kg > 0.0, fmt::format("{}: body '{}' has no mass", who, b->name));
  }

  r.layout = l;
  r.crank_length_m = l.crank_length_m;
  r.rod_length_m = l.rod_length_m;
  for (int i = 0; i < kNumLegs; ++i) {
    const double psi = l.leg_azimuth_rad[i];
    const Vector3d radial(std::cos(psi), std::sin(psi), 0.0);
    const Vector3d tangent(-std::sin(psi), std::cos(psi), 0.0);
    Leg& leg = r.legs[i];
    leg.name = fmt::format("leg{}", i + 1);
    leg.p_BS_B = l.servo_axis_radius_m * radial;
    leg.axis_B = -tangent;
    leg.crank_zero_B = radial;
    leg.p_PBall_P = l.ball_radius_m * radial - Vector3d(0, 0, l.ball_below_plate_m);
    leg.pwm_direction = direction_[i];
  }
  if (r.clearance_ignore.empty()) r.clearance_ignore = {"base/crank", "crank/rod", "rod/plate"};
  const Kinematics check(r);  // throws when the legs cannot be assembled at home
  (void)check;
  return r;
}

}  // namespace stewie::dynamics
