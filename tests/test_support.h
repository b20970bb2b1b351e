#pragma once
// Shared by the tests: the reference robot and its plant, built once per test binary, and
// robots built in C++ for known-answer cases.

#include "dynamics/plant.h"
#include "dynamics/robot_builder.h"
#include "geometry/units.h"
#include "studies/input/robot_file.h"

namespace stewie::testing {

inline const dynamics::Robot& reference_robot() {
  static const dynamics::Robot robot = studies::load_robot(studies::reference_robot_path());
  return robot;
}

inline const dynamics::Plant& reference_plant() {
  static const dynamics::Plant plant(reference_robot());
  return plant;
}

/// A body of one solid part (density 1000 kg/m^3 scaled to `mass_kg`).
inline geometry::Body solid_body(const geometry::Shape& shape, double mass_kg,
                                 const Eigen::Vector3d& position_m = Eigen::Vector3d::Zero()) {
  geometry::Part part;
  part.name = "solid";
  part.shape = shape;
  part.X_BS = Eigen::Isometry3d::Identity();
  part.X_BS.translate(position_m);
  part.material = "test";
  part.density_kgpm3 = 1000.0;
  part.declared_mass_kg = mass_kg;
  geometry::Body body;
  body.parts.push_back(part);
  return body;
}

/// STEWIE's layout (legs at 90/210/330 deg, 22 mm servo axes, 37 mm balls 8 mm below the
/// plate point, 15 mm cranks, 64 mm rods) in simple solids.
inline dynamics::RadialLayout stewie_layout() {
  dynamics::RadialLayout l;
  l.leg_azimuth_rad = {units::deg_to_rad(90.0), units::deg_to_rad(210.0), units::deg_to_rad(330.0)};
  l.servo_axis_radius_m = 0.022;
  l.ball_radius_m = 0.037;
  l.ball_below_plate_m = 0.008;
  l.crank_length_m = 0.015;
  l.rod_length_m = 0.064;
  return l;
}

/// A STEWIE-like robot built in C++ with the given link masses (a 53 g plate, SG-90 servos by
/// default): cranks and rods as thin boxes along their x axes, the plate a disc.
inline dynamics::RobotBuilder stewie_like(double crank_kg = 0.013, double rod_kg = 0.007, double plate_kg = 0.053,
                                          const dynamics::ServoSpec& servo = dynamics::sg90_servo()) {
  dynamics::RobotBuilder b("test-stewie");
  b.layout(stewie_layout()).servo(servo).capacity_N(107.0);
  b.body(dynamics::BodyKind::kCrank, solid_body(geometry::Box{Eigen::Vector3d(0.015, 0.004, 0.003)}, crank_kg,
                                                Eigen::Vector3d(0.0075, 0, 0)));
  b.body(dynamics::BodyKind::kRod, solid_body(geometry::Box{Eigen::Vector3d(0.064, 0.003, 0.003)}, rod_kg,
                                              Eigen::Vector3d(0.032, 0, 0)));
  b.body(dynamics::BodyKind::kPlate, solid_body(geometry::Cylinder{0.0425, 0.004, 2}, plate_kg, Eigen::Vector3d(0, 0, -0.002)));
  b.body(dynamics::BodyKind::kBase, solid_body(geometry::Box{Eigen::Vector3d(0.08, 0.08, 0.004)}, 0.2,
                                               Eigen::Vector3d(0, 0, -0.02)));
  return b;
}

}  // namespace stewie::testing
