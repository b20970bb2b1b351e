#pragma once
// A rigid body as a set of parts, each a shape of some material placed in the body frame.

#include <optional>
#include <string>
#include <vector>

#include "geometry/shapes.h"

namespace stewie::geometry {

struct Part {
  std::string name;
  Shape shape;
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();  ///< shape frame S in body frame B
  std::string material;
  double density_kgpm3 = 0.0;
  /// When set, the part's density is scaled so its mass is this (the shape's inertia
  /// distribution is kept). Used where a table gives a measured mass.
  std::optional<double> declared_mass_kg;
  /// Why the declared mass differs from the shape's (the robot file's `mass_note`): shown in
  /// the mass reconciliation, where a part more than 10 % off is flagged.
  std::string mass_note;
};

struct Body {
  std::string name;
  std::vector<Part> parts;
};

/// Mass properties of one part in its body's frame: from the shape and density, or scaled to
/// the declared mass.
MassProperties part_mass_properties(const Part& part);

/// Mass of the part from its shape and material density alone (no declared mass).
double part_geometric_mass_kg(const Part& part);

/// Mass properties of the whole body in its own frame.
MassProperties body_mass_properties(const Body& body);

}  // namespace stewie::geometry
