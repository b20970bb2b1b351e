#include "dynamics/reactions.h"

#include <Eigen/Dense>

namespace stewie::dynamics {
namespace {
using Eigen::Matrix3d;
using Eigen::Vector3d;
}  // namespace

JointGeometry JointGeometry::of(const Kinematics& kin, const Configuration& config) {
  JointGeometry g;
  const Robot& robot = kin.robot();
  for (int i = 0; i < kNumLegs; ++i) {
    g.p_S[i] = robot.legs[i].p_BS_B;
    g.p_E[i] = kin.elbow_point_B(i, config.servo_rad[i]);
    g.p_ball[i] = kin.ball_point_B(i, config.plate);
    g.axis[i] = robot.legs[i].axis_B;
  }
  return g;
}

MovingMasses MovingMasses::of(const Robot& robot, const Payload& payload) {
  MovingMasses m;
  m.crank = geometry::body_mass_properties(robot.crank);
  // The rotor's reflected inertia turns with the servo angle about the servo axis alone (a
  // geared motor has no reflected inertia about the other two axes): it is armature on the
  // servo coordinate, on the motor side of the output shaft, never part of the crank.
  m.rotor_inertia_kgm2 = robot.servo.rotor_inertia_kgm2;
  m.rod = geometry::body_mass_properties(robot.rod);
  m.plate = geometry::body_mass_properties(robot.plate);
  m.payload = payload;
  m.plate_and_payload = payload.mass_kg > 0.0 ? geometry::combine({m.plate, payload.mass_properties()}) : m.plate;
  return m;
}

MechanismLoads static_loads(const MovingMasses& masses, const BodyPoses& poses, const Vector3d& g,
                            const Vector3d& plate_force) {
  MechanismLoads loads;
  const auto weight = [&](const geometry::MassProperties& mp, const Eigen::Isometry3d& X) {
    BodyLoad l;
    l.p_B = X * mp.p_BoBcm_B;
    l.force_B_N = mp.mass_kg * g;
    return l;
  };
  loads.plate = weight(masses.plate_and_payload, poses.X_BP);
  loads.plate.add_force_at(plate_force, poses.X_BP.translation());
  for (int i = 0; i < kNumLegs; ++i) {
    loads.crank[i] = weight(masses.crank, poses.X_BC[i]);
    loads.rod[i] = weight(masses.rod, poses.X_BR[i]);
  }
  return loads;
}

ReactionSolution solve_reactions(const JointGeometry& g, const MechanismLoads& loads) {
  // Unknowns: F_i, the force of rod i on the plate at its ball. A pin carries no moment about
  // its axis a_i, so rod i's moment balance about its elbow fixes F_i's component along
  // n_i = a_i x d_i / |a_i x d_i| (the rod's in-plane normal):
  //   (a_i x d_i) . F_i = a_i . ((c - E) x W_rod + T_rod).
  // The other two components (along d_i and a_i) follow from the plate's six equilibrium
  // equations, sum F_i + W = 0 and sum (ball_i - p) x F_i + T = 0: a 6x6 solve.
  const BodyLoad& P = loads.plate;
  Eigen::Matrix<double, 6, 6> A;
  Eigen::Matrix<double, 6, 1> b;
  b.head<3>() = -P.force_B_N;
  b.tail<3>() = -P.moment_B_Nm;
  Vector3d known[kNumLegs], dir_d[kNumLegs];
  for (int i = 0; i < kNumLegs; ++i) {
    const Vector3d d = g.p_ball[i] - g.p_E[i];
    const Vector3d axd = g.axis[i].cross(d);
    const BodyLoad& R = loads.rod[i];
    const double rhs = g.axis[i].dot((R.p_B - g.p_E[i]).cross(R.force_B_N) + R.moment_B_Nm);
    known[i] = axd * (rhs / axd.squaredNorm());
    dir_d[i] = d.normalized();
    const Vector3d arm = g.p_ball[i] - P.p_B;
    b.head<3>() -= known[i];
    b.tail<3>() -= arm.cross(known[i]);
    A.block<3, 1>(0, 2 * i) = dir_d[i];
    A.block<3, 1>(0, 2 * i + 1) = g.axis[i];
    A.block<3, 1>(3, 2 * i) = arm.cross(dir_d[i]);
    A.block<3, 1>(3, 2 * i + 1) = arm.cross(g.axis[i]);
  }
  const Eigen::Matrix<double, 6, 1> x = A.partialPivLu().solve(b);
  Eigen::Matrix<double, 9, 1> F;
  for (int i = 0; i < kNumLegs; ++i) F.segment<3>(3 * i) = known[i] + x[2 * i] * dir_d[i] + x[2 * i + 1] * g.axis[i];

  ReactionSolution out;
  for (int i = 0; i < kNumLegs; ++i) {
    const Vector3d F_ball = F.segment<3>(3 * i);
    const Vector3d d = g.p_ball[i] - g.p_E[i];
    const BodyLoad& R = loads.rod[i];
    const BodyLoad& C = loads.crank[i];
    // Rod: F_E - F_ball + W = 0; moments about E.
    const Vector3d F_elbow = F_ball - R.force_B_N;
    const Vector3d M_elbow = d.cross(F_ball) - (R.p_B - g.p_E[i]).cross(R.force_B_N) - R.moment_B_Nm;
    // Crank: the rod pushes back with -F_E and -M_E at E. F_S - F_E + W = 0; moments about S
    // (the servo's torque is the axial part).
    const Vector3d F_servo = F_elbow - C.force_B_N;
    const Vector3d M_servo = (g.p_E[i] - g.p_S[i]).cross(F_elbow) + M_elbow - (C.p_B - g.p_S[i]).cross(C.force_B_N) -
                             C.moment_B_Nm;

    JointReaction& s = out.joints[joint_id(i, JointType::kServo)];
    s.id = joint_id(i, JointType::kServo);
    s.p_BJ_B = g.p_S[i];
    s.axis_B = g.axis[i];
    s.force_B_N = F_servo;
    s.moment_B_Nm = M_servo;
    JointReaction& e = out.joints[joint_id(i, JointType::kElbow)];
    e.id = joint_id(i, JointType::kElbow);
    e.p_BJ_B = g.p_E[i];
    e.axis_B = g.axis[i];
    e.force_B_N = F_elbow;
    e.moment_B_Nm = M_elbow;
    JointReaction& bj = out.joints[joint_id(i, JointType::kBall)];
    bj.id = joint_id(i, JointType::kBall);
    bj.p_BJ_B = g.p_ball[i];
    bj.force_B_N = F_ball;
    out.servo_torque_Nm[i] = g.axis[i].dot(M_servo);
  }
  return out;
}

}  // namespace stewie::dynamics
