#pragma once
// Pieces of a case that several case types share, read from YAML (edge units) into SI.

#include <memory>

#include "dynamics/base_motion.h"
#include "loads/grid.h"
#include "loads/statics/quasi_static.h"
#include "studies/input/config.h"
#include "studies/input/schema.h"

namespace stewie::studies {

// Schema pieces the case types share (studies/input/schema.h).
const MapSpec& pose_spec();
const MapSpec& payload_spec();
std::vector<KeySpec> payload_keys();  ///< payload_kg and payload
KeySpec pose_key(const std::string& meaning);
KeySpec load_factor_key(bool required);
KeySpec rocket_accel_key();
KeySpec factor_of_safety_key();
/// A case's mapping: name and type, then `keys`.
MapSpec case_spec(const std::string& type, const std::string& intro, std::vector<KeySpec> keys);

/// `pose: {roll_deg, pitch_deg, heave_mm}` or `pose: {servo_deg: [a, b, c]}` under `key`;
/// home when absent.
loads::PoseSpec read_pose(const ConfigNode& c, const std::string& key = "pose");

/// `[min, max, steps]` in edge units; `to_si` converts one unit.
loads::Range read_range(const ConfigNode& c, const std::string& key, double lo, double hi, double to_si);

/// `load_factor_g: [x, y, z]`: the apparent gravity in the base frame, m/s^2.
Eigen::Vector3d read_load_factor(const ConfigNode& c, const std::string& key = "load_factor_g");

/// The case's apparent gravity, m/s^2, base frame: from `load_factor_g: [x, y, z]` (g) or
/// `rocket_accel_g: a` (the rocket's acceleration along its axis, so -(a + 1) g along z).
/// Neither: an error when `required`, else the pad's 1 g.
Eigen::Vector3d read_apparent_gravity(const ConfigNode& c, bool required);

/// A direction in the base frame (`[x, y, z]`, not zero), normalised.
Eigen::Vector3d read_direction(const ConfigNode& c, const std::string& key);

/// A table of (frequency in Hz, value) pairs, `[[f, v], ...]`: frequencies increasing and
/// positive, values within [lo, hi]. `shape` names the form in messages.
std::vector<std::pair<double, double>> read_table(const ConfigNode& c, const std::string& key, const std::string& shape,
                                                  double lo, double hi);

/// `payload_kg: m` (a point mass at the plate point) or
/// `payload: {mass_kg, com_mm: [x, y, z], inertia_kgm2: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]}`
/// (centre of mass from the plate point, in the plate frame; inertia about it). Neither: none.
dynamics::Payload read_payload(const ConfigNode& c);

/// The centre of mass and inertia of a payload mapping (`com_mm`, `inertia_kgm2`, checked
/// physical), mass 0: the part of `payload:` the case types share. The caller reads the mass
/// and finishes the mapping.
dynamics::Payload read_payload_shape(const ConfigNode& payload);


}  // namespace stewie::studies
