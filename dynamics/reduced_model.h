#pragma once
// The 3-RRS in its three servo angles: a reduced-coordinate model on Eigen, independent of
// Simbody. It is the fast plant's equations of motion and the kernel of every fast path.
//
// With the servos free the mechanism has three degrees of freedom, and the servo angles q are
// a complete set of coordinates: the plate pose follows by forward kinematics, and every
// body's velocity is linear in qdot through the loop-closure constraints,
//   A(x) [v_P; w_P] = B(q, x) qdot        (A: the 6x6 closure Jacobian at the plate pose x)
// Kane's equations then give
//   M(q) qddot = tau + h(q, qdot, base)
//   M = sum_b m_b Jv_b' Jv_b + Jw_b' I_b Jw_b
//   h = -sum_b Jv_b' m_b (cv_b + transport_b) + Jw_b' (I_b (cw_b + wdot + w x w_b) + w_abs x I_b w_abs)
// over the seven moving bodies (three cranks with the servo rotors' reflected inertia, three
// rods, the plate with its payload), where cv, cw are the accelerations at qddot = 0 and the
// transport terms are those of the moving base frame (specific force, rotation, Coriolis).
// Nothing here is approximated: tests hold it to Simbody's accelerations at 1e-9.

#include "dynamics/base_motion.h"
#include "dynamics/reactions.h"

namespace stewie::dynamics {

/// One moving body's kinematics at a configuration, in B: centre of mass, orientation, central
/// inertia, and its velocity and acceleration as linear functions of qdot and qddot.
struct BodyKinematics {
  double mass_kg = 0.0;
  Eigen::Vector3d p_Bcm_B = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_cm_B = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d Jv = Eigen::Matrix3d::Zero();  ///< d v_cm / d qdot
  Eigen::Matrix3d Jw = Eigen::Matrix3d::Zero();  ///< d w / d qdot
  Eigen::Vector3d cv = Eigen::Vector3d::Zero();  ///< centre-of-mass acceleration at qddot = 0
  Eigen::Vector3d cw = Eigen::Vector3d::Zero();  ///< angular acceleration at qddot = 0
  Eigen::Vector3d v = Eigen::Vector3d::Zero();   ///< centre-of-mass velocity (relative to B)
  Eigen::Vector3d w = Eigen::Vector3d::Zero();   ///< angular velocity (relative to B)
};

/// Everything the equations of motion need at (q, qdot).
struct MechanismKinematics {
  Configuration config;
  std::array<BodyKinematics, kNumLegs> crank, rod;
  BodyKinematics plate;  ///< plate and payload together
  Eigen::Matrix<double, 6, 3> J_P;  ///< [v_P; w_P] of the plate origin per unit qdot
  Eigen::Matrix<double, 6, 1> c_P;  ///< [a_P; alpha_P] at qddot = 0
  Eigen::Vector3d qdot = Eigen::Vector3d::Zero();
  double rotor_inertia_kgm2 = 0.0;  ///< armature on each servo coordinate (MovingMasses)
  bool valid = false;  ///< set by a successful ReducedModel::evaluate
};

/// Absolute accelerations of the plate (origin and rotation), relative to the base and as an
/// accelerometer on it would feel them.
struct PlateMotion {
  Eigen::Vector3d v_BP_B, w_BP_B;        ///< velocity of the plate origin and angular velocity, relative to B
  Eigen::Vector3d a_BP_B, alpha_BP_B;    ///< their rates, relative to B
  Eigen::Vector3d w_abs_B;               ///< absolute angular velocity (base + relative), in B
};

class ReducedModel {
 public:
  explicit ReducedModel(const Robot& robot);

  const Robot& robot() const { return kin_.robot(); }
  const Kinematics& kinematics() const { return kin_; }

  /// Kinematics at (q, qdot): the plate pose by Newton from `*plate` (a warm start, updated in
  /// place), then every body's Jacobians. With `predict`, when `out` holds a previous
  /// evaluation, Newton starts from it moved by J_P dq (one iteration then usually suffices).
  /// Returns false when the loops cannot be closed (the mechanism has left its workspace).
  /// The elbow angles of out->config are not filled (complete_elbows does). Cost: about 1.5 us.
  bool evaluate(const MovingMasses& masses, const Eigen::Vector3d& q, const Eigen::Vector3d& qdot,
                PlatePose* plate, MechanismKinematics* out, bool predict = false) const;
  /// Fills the elbow angles of an evaluated configuration.
  void complete_elbows(MechanismKinematics* k) const;

  /// The mass matrix M and the bias h of M qddot = tau + h (tau: servo torques on the cranks;
  /// plate_force: an extra force at the plate point, in B).
  void dynamics_terms(const MechanismKinematics& k, const BaseState& base, const Eigen::Vector3d& plate_force_B_N,
                      Eigen::Matrix3d* M, Eigen::Vector3d* h) const;

  /// qddot for servo torques tau.
  Eigen::Vector3d accelerations(const MechanismKinematics& k, const BaseState& base, const Eigen::Vector3d& tau_Nm,
                                const Eigen::Vector3d& plate_force_B_N) const;

  /// The d'Alembert loads of every body for the accelerations qddot (its apparent weight
  /// -m f and its inertia), ready for solve_reactions().
  MechanismLoads inertial_loads(const MechanismKinematics& k, const BaseState& base, const Eigen::Vector3d& qddot,
                                const Eigen::Vector3d& plate_force_B_N) const;

  /// The plate's velocity and acceleration for qddot.
  PlateMotion plate_motion(const MechanismKinematics& k, const BaseState& base, const Eigen::Vector3d& qddot) const;
  /// The plate's pose and motion at (q, qdot, qddot) to first order about an evaluated state k
  /// (no Newton solve): pose = k's + J_P (q - q_k), V = J_P qdot, Vdot = J_P qddot + c_P. The
  /// pose error grows as |q - q_k|^2 (1e-8 m at 1 mrad); for sensors between integrator steps.
  PlateMotion predicted_motion(const MechanismKinematics& k, const Eigen::Vector3d& q, const Eigen::Vector3d& qdot,
                               const Eigen::Vector3d& qddot, const BaseState& base, PlatePose* pose) const;

  /// Kinetic energy relative to B, and the potential of the apparent weight -m f (base at
  /// rest, f constant), J.
  double kinetic_energy_J(const MechanismKinematics& k) const;
  double potential_energy_J(const MechanismKinematics& k, const Eigen::Vector3d& f_B_mps2) const;

 private:
  Kinematics kin_;
};

}  // namespace stewie::dynamics
