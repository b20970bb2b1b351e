#pragma once
// Compliant equilibrium: the pose in which the servos, holding their commands through their
// position loops (servo_model.h), balance a quasi-static load. The unknowns are the three servo
// angles; the residual is each servo's torque at rest minus the torque the rigid statics needs
// at that pose (reactions.h), in N m. SUNDIALS KINSOL solves it (Newton with a line search).

#include <string>

#include "dynamics/reactions.h"

namespace stewie::dynamics {

struct EquilibriumResult {
  bool ok = false;
  std::string why;              ///< when !ok: why there is no equilibrium
  Configuration config;         ///< the deflected pose (when ok, or back_driven)
  /// Not ok, but at rest with some servo overpowered: its drive at stall, pushed back from its
  /// command to where the load needs no more than the stall torque (config).
  bool back_driven = false;
  Eigen::Vector3d servo_torque_Nm = Eigen::Vector3d::Zero();  ///< what each servo holds there
  double residual_Nm = 0.0;     ///< largest |servo torque - needed torque| at the answer
  long iterations = 0;
};

/// Solves for the servo angles at rest under `gravity_B_mps2` and `plate_force_B_N` with the
/// servos commanded to `command_rad`. Fails (ok = false, with the reason) when the loads need
/// more than a servo can hold near its command, when the solution lies beyond the servo travel,
/// or when the loops cannot be closed. Cost: tens of kernel evaluations (tens of microseconds).
EquilibriumResult solve_compliant_equilibrium(const Kinematics& kin, const MovingMasses& masses,
                                              const Eigen::Vector3d& command_rad, const Eigen::Vector3d& gravity_B_mps2,
                                              const Eigen::Vector3d& plate_force_B_N);

}  // namespace stewie::dynamics
