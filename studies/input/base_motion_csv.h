#pragma once
// The one reader of base-motion CSV files: a transient's `base_motion` and a flight's `csv`
// profile both come through it.

#include <memory>
#include <string>

#include "dynamics/base_motion.h"

namespace stewie::studies {

/// A base-motion CSV: `t_s, ax, ay, az, wx, wy, wz` per line (the base's specific force in
/// m/s^2 and its angular velocity in rad/s, base frame), '#' comments, an optional header
/// line. Repeated timestamps keep the last row. Throws InputError naming the line and column.
std::shared_ptr<const dynamics::BaseMotion> read_base_motion_csv(const std::string& path);

}  // namespace stewie::studies
