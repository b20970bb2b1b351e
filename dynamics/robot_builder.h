#pragma once
// Builds a Robot in C++: the robot file's reader (studies/input/robot_file.cpp) and the tests both
// go through it, so a robot made in code and one read from YAML are the same kind of thing.
//
//   Robot r = RobotBuilder("bench-rig")
//                 .layout(RadialLayout{...})
//                 .servo(sg90_servo())
//                 .capacity_N(107.0)
//                 .body(BodyKind::kPlate, plate).body(BodyKind::kCrank, crank)
//                 .body(BodyKind::kRod, rod)
//                 .build();

#include <optional>

#include "dynamics/kinematics.h"
#include "dynamics/robot.h"

namespace stewie::dynamics {

// Defaults for the servo's position loop where a robot file gives none. Each is an ASSUMPTION
// derived from the servo's own limits, so that it scales to another servo (reasons in
// robot_builder.cpp).
double default_position_gain_Nm_per_rad(double stall_torque_Nm);
double default_rotor_inertia_kgm2(double stall_torque_Nm, double no_load_speed_radps);
/// The gear train's strength where the robot file gives none: 2 x stall torque (ASSUMPTION for
/// nylon gears; the basis is in robot_builder.cpp and docs/loads.md).
double default_gear_strength_Nm(double stall_torque_Nm);
inline constexpr double kDefaultDeadband_us = 10.0;  ///< SG-90 datasheet: "dead band 10 us"
inline constexpr double kDefaultFrame_hz = 50.0;     ///< the standard 20 ms servo frame
/// The gear train's end stops: 5 deg beyond the ends of the pulse range (an SG-90's output
/// turns about 180 deg over its pulses and stops a few degrees past them). ASSUMPTION.
double default_hard_stop_rad(double pwm_range_rad);

/// The SG-90 as the reference robot file describes it (the paper's 2.5 kg-cm and 0.1 s/60 deg,
/// +-30 deg travel, 500/1450/2400 us over 180 deg) with the default loop dynamics.
ServoSpec sg90_servo();

class RobotBuilder {
 public:
  explicit RobotBuilder(std::string name);
  /// Starts from an existing robot: change what differs, then build() again.
  explicit RobotBuilder(const Robot& robot);

  RobotBuilder& source_file(std::string path);
  RobotBuilder& layout(const RadialLayout& layout);
  RobotBuilder& servo(const ServoSpec& servo);
  /// Per leg: +1 when a longer pulse raises the crank tip (default +1 for every leg).
  RobotBuilder& pwm_direction(const std::array<double, kNumLegs>& direction);
  RobotBuilder& capacity_N(double capacity);
  RobotBuilder& capacity_basis(Robot::CapacityBasis basis, bool includes_factor_of_safety);
  /// Compliance of links and joints (default: rigid).
  RobotBuilder& structure(const Structure& structure);
  RobotBuilder& servo_shaft(const std::optional<ServoShaft>& shaft);
  RobotBuilder& allowables(const JointAllowables& allowables);
  /// The two MPU6050s (default: mpu6050_spec() at the plate and base origins).
  RobotBuilder& imus(const ImuSpec& plate, const ImuSpec& base);
  RobotBuilder& ground_to_base_m(double height);
  RobotBuilder& body(BodyKind which, geometry::Body body);
  RobotBuilder& clearance_ignore(std::vector<std::string> pairs);
  RobotBuilder& note(std::string note);

  /// Checks and returns the robot. Throws std::invalid_argument naming what is missing or
  /// inconsistent, and std::runtime_error when the legs cannot be assembled at home.
  Robot build() const;

 private:
  Robot robot_;
  std::optional<RadialLayout> layout_;
  std::array<double, kNumLegs> direction_ = {1.0, 1.0, 1.0};
  bool has_servo_ = false;
};

}  // namespace stewie::dynamics
