// The only translation unit of the dynamics layer that includes Simbody.
#include "dynamics/model.h"

#include <Eigen/Dense>
#include <Simbody.h>
#include <fmt/format.h>
#include <stdexcept>

namespace stewie::dynamics {
namespace {
using SimTK::MobilizedBody;
using SimTK::Rotation;
using SimTK::Transform;
using SimTK::Vec3;

Vec3 to_simtk(const Eigen::Vector3d& v) { return Vec3(v.x(), v.y(), v.z()); }
Eigen::Vector3d to_eigen(const Vec3& v) { return {v[0], v[1], v[2]}; }
SimTK::Mat33 to_simtk(const Eigen::Matrix3d& m) {
  SimTK::Mat33 out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = m(i, j);
  return out;
}
Eigen::Matrix3d to_eigen(const Rotation& R) {
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = R[i][j];
  return out;
}

SimTK::Body::Rigid rigid_body(const geometry::Body& body) {
  const geometry::MassProperties mp = geometry::body_mass_properties(body);
  // Simbody takes the inertia about the body origin, not about the centre of mass.
  const Eigen::Matrix3d I = geometry::inertia_about_origin(mp);
  return SimTK::Body::Rigid(SimTK::MassProperties(
      mp.mass_kg, to_simtk(mp.p_BoBcm_B),
      SimTK::Inertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2))));
}

// A frame with origin p, x along x_dir and z along z_dir (orthonormal inputs).
Transform frame(const Eigen::Vector3d& p, const Eigen::Vector3d& x_dir, const Eigen::Vector3d& z_dir) {
  Eigen::Matrix3d R;
  R.col(0) = x_dir;
  R.col(1) = z_dir.cross(x_dir);
  R.col(2) = z_dir;
  return Transform(Rotation(to_simtk(R), true), to_simtk(p));
}
}  // namespace

struct Model::Impl {
  Robot robot;
  Kinematics kinematics;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::Force::Gravity gravity{forces, matter, SimTK::UnitVec3(0, 0, -1), 0.0};
  SimTK::Force::DiscreteForces discrete{forces, matter};
  MobilizedBody::Pin crank[kNumLegs];
  MobilizedBody::Pin rod[kNumLegs];
  MobilizedBody::Free plate;
  SimTK::Constraint::Ball ball[kNumLegs];
  SimTK::State model_state;  // realized to Instance stage; copied for every evaluation

  explicit Impl(const Robot& r) : robot(r), kinematics(r) {
    const SimTK::Body::Rigid crank_body = rigid_body(robot.crank);
    const SimTK::Body::Rigid rod_body = rigid_body(robot.rod);
    for (int i = 0; i < kNumLegs; ++i) {
      const Leg& leg = robot.legs[i];
      crank[i] = MobilizedBody::Pin(matter.Ground(), frame(leg.p_BS_B, leg.crank_zero_B, leg.axis_B),
                                    crank_body, Transform());
      rod[i] = MobilizedBody::Pin(crank[i], Transform(Vec3(robot.crank_length_m, 0, 0)), rod_body,
                                  Transform());
      SimTK::Motion::Steady(crank[i], 0.0);  // the servo holds its angle
    }
    plate = MobilizedBody::Free(matter.Ground(), Transform(), rigid_body(robot.plate), Transform());
    for (int i = 0; i < kNumLegs; ++i) {
      ball[i] = SimTK::Constraint::Ball(rod[i], Vec3(robot.rod_length_m, 0, 0), plate,
                                        to_simtk(robot.legs[i].p_PBall_P));
    }
    system.realizeTopology();
    model_state = system.getDefaultState();
    system.realizeModel(model_state);
    system.realize(model_state, SimTK::Stage::Instance);
  }

  SimTK::State state_at(const Configuration& c) const {
    SimTK::State s = model_state;
    for (int i = 0; i < kNumLegs; ++i) {
      crank[i].setOneQ(s, 0, c.servo_rad[i]);
      rod[i].setOneQ(s, 0, c.elbow_rad[i]);
    }
    // The Free mobilizer's q holds a quaternion: set the whole transform, never one entry.
    plate.setQToFitTransform(
        s, Transform(Rotation(to_simtk(c.plate.R_BP), true), to_simtk(c.plate.p_BP_B)));
    return s;
  }
};

Model::Model(const Robot& robot) : impl_(std::make_unique<Impl>(robot)) {
  // Mobility from the rank of the constraint Jacobian at home.
  SimTK::State s = impl_->state_at(
      impl_->kinematics.forward(Eigen::Vector3d::Zero()).config);
  impl_->system.realize(s, SimTK::Stage::Position);
  SimTK::Matrix G;
  impl_->matter.calcG(s, G);
  Eigen::MatrixXd Ge(G.nrow(), G.ncol());
  for (int i = 0; i < G.nrow(); ++i)
    for (int j = 0; j < G.ncol(); ++j) Ge(i, j) = G(i, j);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Ge);
  // Rank tolerance: singular values below 1e-9 of the largest are numerically zero (the
  // entries of G are O(1) and O(0.05 m); round-off is ~1e-16 of them).
  svd.setThreshold(1e-9);
  topology_.links = 2 + 2 * kNumLegs;
  topology_.revolute_joints = 2 * kNumLegs;
  topology_.ball_joints = kNumLegs;
  topology_.mobilities = s.getNU();
  topology_.constraint_equations = static_cast<int>(Ge.rows());
  topology_.constraint_rank = static_cast<int>(svd.rank());
  topology_.dof = topology_.mobilities - topology_.constraint_rank;
  const int J = topology_.revolute_joints + topology_.ball_joints;
  topology_.gruebler_dof =
      6 * (topology_.links - 1 - J) + topology_.revolute_joints * 1 + topology_.ball_joints * 3;
}

Model::~Model() = default;

const Robot& Model::robot() const { return impl_->robot; }
const Kinematics& Model::kinematics() const { return impl_->kinematics; }

StaticSolution Model::solve_static(const Configuration& config, const StaticLoad& load) const {
  const Impl& m = *impl_;
  SimTK::State s = m.state_at(config);
  m.gravity.setGravityVector(s, to_simtk(load.gravity_B_mps2));
  m.system.realize(s, SimTK::Stage::Position);  // the plate point's location is needed below
  m.discrete.clearAllBodyForces(s);
  m.discrete.addForceToBodyPoint(s, m.plate, Vec3(0), to_simtk(load.plate_force_B_N));
  m.system.realize(s, SimTK::Stage::Acceleration);

  StaticSolution out;
  out.constraint_error_m = s.getQErr().size() ? SimTK::max(SimTK::abs(s.getQErr())) : 0.0;

  SimTK::Vector_<SimTK::SpatialVec> reactions;
  m.matter.calcMobilizerReactionForces(s, reactions);
  SimTK::Vector motion_forces;
  m.matter.findMotionForces(s, motion_forces);

  const Robot& robot = m.robot;
  for (int i = 0; i < kNumLegs; ++i) {
    const std::string leg = robot.legs[i].name;
    // Servo pin: reaction on the crank at M (on the servo axis), in Ground.
    JointReaction servo{leg + ".servo", "revolute", "base", leg + ".crank"};
    const Transform& X_GC = m.crank[i].getBodyTransform(s);
    servo.p_BJ_B = to_eigen(X_GC.p());
    servo.axis_B = robot.legs[i].axis_B;
    servo.moment_B_Nm = to_eigen(reactions[m.crank[i].getMobilizedBodyIndex()][0]);
    servo.force_B_N = to_eigen(reactions[m.crank[i].getMobilizedBodyIndex()][1]);

    JointReaction elbow{leg + ".elbow", "revolute", leg + ".crank", leg + ".rod"};
    const Transform& X_GR = m.rod[i].getBodyTransform(s);
    elbow.p_BJ_B = to_eigen(X_GR.p());
    elbow.axis_B = to_eigen(X_GR.z());
    elbow.moment_B_Nm = to_eigen(reactions[m.rod[i].getMobilizedBodyIndex()][0]);
    elbow.force_B_N = to_eigen(reactions[m.rod[i].getMobilizedBodyIndex()][1]);

    // Ball: Simbody reports the constraint force on body 2 (the plate) in the plate frame with
    // the sign of a constraint force, i.e. minus what the rod exerts (pinned by
    // tests/dynamics/model_test.cpp against plate equilibrium).
    JointReaction ball{leg + ".ball", "ball", leg + ".rod", "plate"};
    const Transform& X_GP = m.plate.getBodyTransform(s);
    ball.p_BJ_B = to_eigen(X_GP * to_simtk(robot.legs[i].p_PBall_P));
    ball.force_B_N = -to_eigen(X_GP.R() * m.ball[i].getBallReactionForceOnBody2(s));

    // Motion multipliers are minus the torque the servo applies to its crank.
    out.servo_torque_Nm[i] = -m.crank[i].getOneFromUPartition(s, 0, motion_forces);
    out.joints.push_back(servo);
    out.joints.push_back(elbow);
    out.joints.push_back(ball);
  }
  const SimTK::SpatialVec& fr = reactions[m.plate.getMobilizedBodyIndex()];
  out.plate_free_reaction << to_eigen(fr[0]), to_eigen(fr[1]);
  return out;
}

PlatePose Model::assemble_with_simbody(const Eigen::Vector3d& servo_rad,
                                       const Configuration& guess) const {
  const Impl& m = *impl_;
  SimTK::State s = m.state_at(guess);
  for (int i = 0; i < kNumLegs; ++i) m.crank[i].setOneQ(s, 0, servo_rad[i]);
  SimTK::Assembler assembler(m.system);
  assembler.setSystemConstraintsWeight(1);
  assembler.setAccuracy(1e-13);
  for (int i = 0; i < kNumLegs; ++i) assembler.lockMobilizer(m.crank[i].getMobilizedBodyIndex());
  assembler.initialize(s);
  assembler.assemble();
  s = assembler.getInternalState();
  m.system.realize(s, SimTK::Stage::Position);
  const Transform& X_GP = m.plate.getBodyTransform(s);
  PlatePose pose;
  pose.p_BP_B = to_eigen(X_GP.p());
  pose.R_BP = to_eigen(X_GP.R());
  return pose;
}

}  // namespace stewie::dynamics
