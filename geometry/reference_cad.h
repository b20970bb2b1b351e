#pragma once
// STEWIE's parts as real CAD: OpenCASCADE solids (plates with holes, cranks with pin holes and
// a servo-horn hub, rods, ball joints, servo bodies) written as a STEP assembly whose product
// names the robot file maps to bodies. Each product is modelled in its body's own frame (see
// dynamics/robot.h), so the robot file places it with an identity transform.

#include <map>
#include <string>
#include <vector>

#include "geometry/mesh.h"
#include "geometry/shapes.h"

namespace stewie::geometry {

struct ReferenceCadParams {
  // top_plate (plate frame: top surface at z = 0)
  double plate_radius_m = 0.0425;
  double plate_thickness_m = 0.004;
  std::vector<Eigen::Vector2d> socket_xy_m;   ///< ball-joint sockets (through holes)
  double socket_diameter_m = 0.006;
  double centre_hole_diameter_m = 0.012;
  // link1 (crank frame: servo axis along z at the origin, elbow at (crank_length, 0, 0))
  double crank_length_m = 0.015;
  Eigen::Vector3d crank_box_m = {0.025, 0.010, 0.006};
  double crank_box_centre_x_m = 0.0075;
  double pin_hole_diameter_m = 0.003;
  double hub_radius_m = 0.0035;  ///< servo-horn hub on the servo side of the crank
  double hub_length_m = 0.004;
  // link2 and ball_joint (rod frame: elbow at the origin, ball centre at (rod_length, 0, 0))
  double rod_radius_m = 0.0025;
  double rod_length_m = 0.064;
  double ball_radius_m = 0.006;  ///< the ball_joint product is centred on its own origin
  // base: plates centred on their own origin, servo body centred on its own origin
  double base_plate_thickness_m = 0.002;
  double middle_plate_thickness_m = 0.0025;
  double cable_hole_diameter_m = 0.010;
  Eigen::Vector3d servo_box_m = {0.0118, 0.0222, 0.0227};
};

/// One placed product in the assembly (for viewers; the robot file does its own placing).
struct ProductInstance {
  std::string product;
  Eigen::Isometry3d X_WP = Eigen::Isometry3d::Identity();
};

/// Where a product's own frame sits in the frame of the part it is, as a robot file places that
/// part's analytic shape (stewie-solids.yaml: a cylinder or box centred on its frame, a sphere
/// on its centre). top_plate's frame is on its top face (the shape's centre is half its
/// thickness below), link1's on the servo axis (the box's centre is crank_box_centre_x_m along
/// x), link2's at the elbow (the rod's centre is half its length along x); the others' frames
/// are their centres. An assembly places a product at X_WS * product_frame_in_part().
Eigen::Isometry3d product_frame_in_part(const ReferenceCadParams& params, const std::string& product);

/// STEP application protocols the writer can produce.
enum class StepSchema { kAP203, kAP214, kAP242 };

/// Writes the products top_plate, link1, link2, ball_joint, base_plate, middle_plate and servo
/// as a STEP assembly "stewie" (AP214 by default) with the given instances, lengths in mm.
/// Throws CadError on failure.
void write_reference_step(const ReferenceCadParams& params, const std::vector<ProductInstance>& instances,
                          const std::string& path, StepSchema schema = StepSchema::kAP214);

/// Writes any robot's parts as a STEP assembly "stewie": one product per name, the solid of its
/// analytic shape (box, cylinder, tube, sphere) centred on its own frame as geometry/shapes.h
/// defines them, so that an instance is placed at the part's X_WS. A mesh shape is refused
/// (CadError).
void write_shapes_step(const std::map<std::string, Shape>& products, const std::vector<ProductInstance>& instances,
                       const std::string& path, StepSchema schema = StepSchema::kAP214);

}  // namespace stewie::geometry
