#pragma once
// The robot description: geometry, bodies and servo of a 3-RRS, in SI units and the base
// frame B. Built once from a robot file and then never changed.
//
// Frames (see docs/conventions.md):
//   B  base: origin at the centre of the three servo axes, z up (from base toward plate).
//   C  crank (one per leg): origin on the servo axis, x along the crank toward the elbow,
//      z along the servo axis.
//   R  rod (one per leg): origin on the elbow axis, x along the rod toward the ball centre,
//      z along the elbow axis.
//   P  plate: origin at the plate reference point (where payload and plate forces act),
//      z normal to the plate.

#include <array>
#include <string>
#include <vector>

#include "geometry/body.h"

namespace stewie::dynamics {

inline constexpr int kNumLegs = 3;

struct Leg {
  std::string name;                ///< "leg1", "leg2", "leg3"
  Eigen::Vector3d p_BS_B;          ///< a point on the servo axis (crank frame origin)
  Eigen::Vector3d axis_B;          ///< servo (and elbow) axis, unit; positive angle raises the crank tip
  Eigen::Vector3d crank_zero_B;    ///< crank direction at servo angle 0, unit, perpendicular to axis
  Eigen::Vector3d p_PBall_P;       ///< ball centre in the plate frame
};

struct ServoSpec {
  std::string model;
  double stall_torque_Nm = 0.0;
  double no_load_speed_radps = 0.0;
  double min_angle_rad = 0.0;  ///< travel limits, measured from the crank's zero direction
  double max_angle_rad = 0.0;
  double pwm_min_us = 0.0;
  double pwm_neutral_us = 0.0;
  double pwm_max_us = 0.0;
  double mass_kg = 0.0;
};

struct Robot {
  std::string name;
  std::string source_file;  ///< the robot file it was read from (for messages)
  double crank_length_m = 0.0;
  double rod_length_m = 0.0;  ///< elbow axis to ball centre
  double ground_to_base_m = 0.0;  ///< height of frame B above the ground (reporting only)
  std::array<Leg, kNumLegs> legs;
  ServoSpec servo;
  double capacity_N = 0.0;  ///< rated load of the whole robot

  /// Pairs of bodies or parts that may touch (joined there), as "a/b" where a and b are a body
  /// ("crank") or a body's part ("rod.ball_joint"). Leg bodies pair within one leg.
  std::vector<std::string> clearance_ignore;
  std::vector<std::string> notes;  ///< how CAD was read: units used, repairs made

  geometry::Body base;   ///< fixed: base and middle plates, servo bodies (reporting only)
  geometry::Body crank;  ///< in frame C; the same for every leg
  geometry::Body rod;    ///< in frame R; the same for every leg
  geometry::Body plate;  ///< in frame P
};

/// Mass of every body that moves relative to the base: plate, 3 cranks, 3 rods.
double moving_mass_kg(const Robot& robot);

}  // namespace stewie::dynamics
