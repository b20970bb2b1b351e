#pragma once
// The top plate flexible in the vibration cases' linear model (robot file `structure: {plate:
// flexible}`; docs/fe.md, "A flexible plate in the mechanism's modes"). The plate's FE model is
// reduced by Craig-Bampton at its three ball seats (loads/fe/craig_bampton.h); its shapes lose
// their rigid-body content (a mass-orthogonal projection onto the plate's six rigid motions),
// and the independent rest, three interface-strain shapes and the fixed-interface modes, become
// new coordinates eta beside the rigid model's x. The plate's rigid motion stays what x gives
// it (a mean-axis floating frame: the deformation carries no momentum of its own).
//
// What eta adds to M x'' + C x' + K x = -Gamma a:
//   the deformation's own mass and stiffness (its K also in K_structure: hysteretic damping);
//   the ball bushings: rod tip to ball centre now includes the seat's deformation, so each
//     bushing's energy 1/2 d' K_b d (dynamics/simbody_model.cpp) couples x and eta;
//   the payload: fixed to the plate's load patch, it moves with the patch's mean translation
//     and rotation (the patch's area-weighted rigid fit), so its inertia couples x and eta, and
//     the base's acceleration drives eta through it (Gamma's new rows; the plate's own rows are
//     zero: its shapes are mass-orthogonal to rigid motion).
// Outputs: the ball joints' forces gain -K_b times the seat's motion; the plate accelerometer
// reads the floating frame's origin (the plate's rigid motion, not the deformation at its
// mount) and the gear torques their servo's acceleration, both from the coupled dynamics. The
// servo and elbow joints' forces keep the rigid-plate model's maps (no eta columns).
// Restriction: the ball joints must be bushings (`structure: {joints: true}`).

#include <Eigen/Core>

#include "dynamics/linear_model.h"
#include "dynamics/robot.h"
#include "loads/fe/craig_bampton.h"
#include "loads/fe/part_model.h"

namespace stewie::loads {

struct PlateReductionOptions {
  double mesh_size_m = 3.5e-3;
  int modes = 8;
  double youngs_scale = 1.0;  ///< E times this (a check's stiff plate)
};

/// The plate's deformation coordinates, in its shape frame S.
struct PlateDeformation {
  fe::PartModel part;
  fe::CraigBampton cb;
  int p = 0;                ///< coordinates: the interface-strain shapes, then the modes
  Eigen::MatrixXd shapes_S;  ///< 3 n x p (m), mass-orthogonal to the six rigid motions
  Eigen::MatrixXd M, K;      ///< p x p (kg, N/m)
  Eigen::MatrixXd ball_S;    ///< 9 x p: each ball centre's displacement (S)
  /// The largest rigid-body content left in a shape: |R' M s| over |R' M R| |s|, dimensionless.
  double rigid_residual = 0.0;
};

/// Meshes the robot's plate (its heaviest part), reduces it and projects out its rigid motion.
/// Throws fe::SolverError, geometry::MeshingError or std::runtime_error.
PlateDeformation reduce_plate(const dynamics::Robot& robot, const PlateReductionOptions& options);

/// Ball joint `leg`'s bushing at the rigid model's equilibrium: its stiffness K_B (B, N/m,
/// stiffer along the rod: the socket in series with the rod's E A / L, as
/// dynamics/simbody_model.cpp has it) and the map L (3 x n) of d, the ball centre on the plate
/// less the rod's tip. The bushing's force on the plate is -K_B d.
struct BallBushing {
  Eigen::Matrix3d K_B = Eigen::Matrix3d::Zero();
  Eigen::MatrixXd L;
};
BallBushing ball_bushing(const dynamics::LinearModel& rigid, const dynamics::Robot& robot, int leg);

/// The rigid model with the plate's deformation coupled in (n grows by plate.p). Throws
/// std::invalid_argument when the ball joints are not bushings.
dynamics::LinearModel with_flexible_plate(const dynamics::LinearModel& rigid, const dynamics::Robot& robot,
                                          const dynamics::Payload& payload, const PlateDeformation& plate);

}  // namespace stewie::loads
