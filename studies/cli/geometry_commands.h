#pragma once
// The `stewie geometry ...` commands: inspect a CAD file, write STEWIE's reference CAD, export
// an assembled robot to glTF.

#include <string>

#include "dynamics/robot.h"
#include "dynamics/kinematics.h"
#include "geometry/cad_import.h"
#include "geometry/reference_cad.h"

namespace stewie::studies {

/// Prints (or as JSON) the parts, units, bounding box, mesh health and mass properties of a
/// STEP or mesh file. Returns the exit code: 0, or 1 when some part has no closed volume.
/// Throws geometry::CadError when the file cannot be read.
int inspect_geometry(const std::string& path, geometry::LengthUnit units_if_unstated, bool units_given, bool json);

/// Applies the safe repairs (merge duplicate vertices, orient consistently, face outward) to a
/// one-part mesh file, listing each repair and anything still wrong. When the result bounds a
/// solid it is written (.stl, .obj or .ply, in the file's units; a temporary then a rename) and
/// 0 returned; otherwise nothing is written and 1 returned.
int repair_geometry(const std::string& in, const std::string& out, geometry::LengthUnit units_if_unstated);

/// Builds STEWIE's parts as OpenCASCADE solids from a robot file's parametric description and
/// writes DIR/stewie.step plus <product>.stl / .obj / .ply (mm) for each product.
void make_reference_cad(const std::string& robot_path, const std::string& out_dir);

/// Writes the robot assembled at a pose (roll, pitch in rad, heave in m) as a glTF file.
void export_gltf(const std::string& robot_path, double roll_rad, double pitch_rad, double heave_m,
                 const std::string& out_path);

/// Writes `robot`'s parts as STEWIE's reference STEP assembly (geometry/reference_cad.h) at the
/// pose `config`: each part becomes an instance of the product of its name, placed so that the
/// product sits where the robot places the part. Returns the instances. The reference robot's
/// solids (stewie-solids.yaml, whose part names are the reference products) become the detailed
/// reference products; any other robot's parts are written as their own analytic shapes
/// (geometry::write_shapes_step; a mesh part is refused).
std::vector<geometry::ProductInstance> write_robot_step(const dynamics::Robot& robot, const dynamics::Configuration& config,
                                                         const std::string& path);

}  // namespace stewie::studies
