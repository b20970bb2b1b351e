#pragma once
// A robot as MuJoCo MJCF: the same bodies, joints, loop closures and servos as the Simbody
// model, for an independent simulator to check stewie's mechanics against
// (tests/dynamics/mujoco_crosscheck_test.cpp; docs/mujoco.md). A plain XML writer: nothing
// here includes MuJoCo.
//
// The mapping (frames as in robot.h, the MJCF world frame is the base frame B):
//   base          a body without joints (welded to the world) with the base's mass properties
//   legN.crank    a child of base at its home pose X_BC, hinge `legN.servo` about its z axis
//   legN.rod      a child of the crank at its home pose, hinge `legN.elbow` about its z axis
//   plate         a top-level body with a free joint at the home plate pose X_BP (the payload,
//                 when given, is folded into its inertial, as MovingMasses::plate_and_payload)
//   legN.ball     a `connect` equality: the rod tip (rod_length, 0, 0) in R to the plate
//   legN.servo    a position actuator on the servo hinge (servo_model.h below saturation)
// The model is written assembled at the home pose (every servo at 0), so qpos0 is the home
// configuration: a connect takes its second anchor from qpos0, and at qpos0 the hinges read
//   servo angle = qpos(legN.servo),  elbow angle = elbow_home + qpos(legN.elbow).
// Mass properties are exactly those the Simbody model uses, except that the servo rotor's
// reflected inertia J goes on the servo hinge as `armature` (MuJoCo's own rotor model) instead
// of into the crank's inertia as a thin disc (J/2, J/2, J): the same dynamics while the base
// does not rotate, the only base motion an MJCF world can have.

#include <memory>
#include <string>
#include <vector>

#include "dynamics/robot.h"
#include "geometry/mesh.h"
#include "geometry/units.h"

namespace stewie::dynamics {

struct MjcfOptions {
  /// Folded into the plate body's inertial (exactly as stewie's plants fix it to the plate).
  Payload payload;
  /// Written as <option gravity>: the apparent gravity, -f_B (the pad: -g0 z).
  Eigen::Vector3d gravity_B_mps2 = Eigen::Vector3d(0.0, 0.0, -units::kStandardGravity_mps2);
  double timestep_s = 2e-4;
  /// The connects' solref time constant and solimp impedance. MuJoCo's equality constraints
  /// are soft; these are stiff (with MuJoCo's default 0.02 s / 0.9 the plate sags centimetres
  /// under a boost load). MuJoCo raises the time constant to 2 timesteps if it is smaller.
  double connect_timeconst_s = 0.001;
  double connect_impedance = 0.9999;
  /// Write the CAD meshes (and meshes of shapes MJCF has no primitive for) as binary STL files;
  /// false: primitive geoms only, meshes left out (noted in the XML).
  bool meshes = true;
};

/// A mesh the document refers to: `file` relative to the XML's directory, in metres.
struct MjcfMeshFile {
  std::string file;
  std::shared_ptr<const geometry::TriangleMesh> mesh;
};

struct MjcfDocument {
  std::string xml;
  std::vector<MjcfMeshFile> meshes;
  std::vector<std::string> notes;  ///< what the export could not map exactly (also comments in the XML)
};

/// The MJCF text of a robot and the meshes it names. `mesh_dir`: the directory, relative to the
/// XML file, that the mesh files go in (MJCF `meshdir`). Pure: writes no file. Throws
/// std::runtime_error when the robot cannot be assembled at home.
MjcfDocument mjcf_document(const Robot& robot, const MjcfOptions& options, const std::string& mesh_dir);

/// Writes the MJCF of a robot to `path` and its meshes into `<stem>.meshes/` beside it. Each file
/// is written whole (a temporary beside it, then a rename), so a reader never sees half a model.
/// Returns the document written. Throws std::runtime_error naming the file that cannot be written.
MjcfDocument write_mjcf(const Robot& robot, const std::string& path, const MjcfOptions& options = {});

}  // namespace stewie::dynamics
