#pragma once
// Rigid-body mass properties and how to combine and move them.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace stewie::geometry {

/// Mass properties of a rigid body expressed in a frame B.
/// `p_BoBcm_B`: centre of mass from B's origin, in B. `I_Bcm_B`: inertia about the centre of
/// mass, in B's axes. SI: kg, m, kg m^2.
struct MassProperties {
  double mass_kg = 0.0;
  Eigen::Vector3d p_BoBcm_B = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_Bcm_B = Eigen::Matrix3d::Zero();
};

/// The same body's mass properties expressed in frame A, given the pose X_AB of B in A.
MassProperties reexpress(const MassProperties& mp_B, const Eigen::Isometry3d& X_AB);

/// Mass properties of several bodies rigidly joined, all expressed in the same frame.
MassProperties combine(const std::vector<MassProperties>& parts);

/// Inertia about the frame origin Bo (not the centre of mass), by the parallel-axis theorem.
Eigen::Matrix3d inertia_about_origin(const MassProperties& mp);

/// Scales mass and inertia by `factor` (a density change that keeps the shape).
MassProperties scaled(const MassProperties& mp, double factor);

}  // namespace stewie::geometry
