#pragma once
// The robot drawn at a pose as an inline SVG for the reports: two orthographic views (from the
// front, looking along +y, and from the side, looking along -x), made from the same placed
// parts as the glTF export (dynamics::place_parts, geometry::tessellate), with one joint marked.

#include <Eigen/Core>
#include <string>

#include "dynamics/kinematics.h"

namespace stewie::studies {

struct RobotSvgMark {
  Eigen::Vector3d p_B_m = Eigen::Vector3d::Zero();  ///< the point to mark, base frame, m
  std::string label;                                ///< e.g. "leg2.ball 41.3 N"
};

/// An <svg> element, width_px wide, showing the robot at `config` in both views side by side.
/// Moving bodies and the base are drawn in different colours; the mark is a red ring with its
/// label. Self-contained (no scripts, no external references).
std::string robot_svg(const dynamics::Robot& robot, const dynamics::Configuration& config, const RobotSvgMark& mark,
                      int width_px = 520);

}  // namespace stewie::studies
