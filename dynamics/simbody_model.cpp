// The Simbody model: its systems (rigid and flexible), statics, forward dynamics and the
// Simbody plant. Simbody's headers are in this file, simbody_linearize.cpp and
// simbody_system.h only.
#include "dynamics/simbody_model.h"

#include <Eigen/Dense>
#include <fmt/format.h>

#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "dynamics/servo_model.h"
#include "dynamics/simbody_system.h"

namespace stewie::dynamics {
namespace {
using SimTK::MobilizedBody;
using SimTK::Rotation;
using SimTK::State;
using SimTK::Transform;
using SimTK::Vec3;
using simbody::to_eigen;
using simbody::to_simtk;

SimTK::Body::Rigid rigid_body(const geometry::MassProperties& mp) {
  // Simbody takes the inertia about the body origin, not about the centre of mass.
  const Eigen::Matrix3d I = geometry::inertia_about_origin(mp);
  return SimTK::Body::Rigid(SimTK::MassProperties(
      mp.mass_kg, to_simtk(mp.p_BoBcm_B), SimTK::Inertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2))));
}

// A frame with origin p, x along x_dir and z along z_dir (orthonormal inputs).
Transform frame(const Eigen::Vector3d& p, const Eigen::Vector3d& x_dir, const Eigen::Vector3d& z_dir) {
  Eigen::Matrix3d R;
  R.col(0) = x_dir;
  R.col(1) = z_dir.cross(x_dir);
  R.col(2) = z_dir;
  return Transform(Rotation(to_simtk(R), true), to_simtk(p));
}

// A bushing's frames are a joint's frames with the axes turned so that x is the joint's axis:
// (x, y, z) = (z, x, y) of the crank or rod frame. Its first rotation is then the joint angle,
// and its other two rotations bend and twist the link in the link's own axes.
Rotation axis_first() {
  Eigen::Matrix3d R;
  R << 0, 1, 0, 0, 0, 1, 1, 0, 0;  // columns: the bushing's x, y, z in the link frame
  return Rotation(to_simtk(R), true);
}

const BaseMotion* base_motion_of(const SimTK::GeneralForceSubsystem& forces, const simbody::StateSlots& slots,
                                 const State& s) {
  return SimTK::Value<const BaseMotion*>::downcast(forces.getDiscreteVariable(s, slots.base_motion)).get();
}

// Series stiffness of members, each infinite when rigid; infinite overall means rigid.
double series(std::initializer_list<double> k) {
  double c = 0.0;
  for (double v : k) c += std::isfinite(v) ? 1.0 / v : 0.0;
  return c > 0.0 ? 1.0 / c : std::numeric_limits<double>::infinity();
}
constexpr double kRigid = std::numeric_limits<double>::infinity();
}  // namespace

namespace {
// -m f on every moving body: uniform gravity and the base's acceleration together.
class FieldForce : public SimTK::Force::Custom::Implementation {
 public:
  explicit FieldForce(const SimbodyModel::System* sys) : sys_(sys) {}
  void calcForce(const State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces, SimTK::Vector_<Vec3>&,
                 SimTK::Vector&) const override {
    const BaseMotion* motion = base_motion_of(sys_->forces, sys_->slots, s);
    if (!motion) return;
    const Vec3 f_G = sys_->base.getBodyRotation(s) * to_simtk(motion->at(s.getTime()).f_B_mps2);
    for (const MobilizedBody& b : sys_->moving) {
      b.applyForceToBodyPoint(s, b.getBodyMassCenterStation(s), -b.getBodyMass(s) * f_G, body_forces);
    }
  }
  SimTK::Real calcPotentialEnergy(const State& s) const override {
    // The potential of a constant field (base at rest): sum m f . p_cm.
    const BaseMotion* motion = base_motion_of(sys_->forces, sys_->slots, s);
    if (!motion) return 0.0;
    const Vec3 f_G = sys_->base.getBodyRotation(s) * to_simtk(motion->at(s.getTime()).f_B_mps2);
    SimTK::Real V = 0.0;
    for (const MobilizedBody& b : sys_->moving) V += b.getBodyMass(s) * SimTK::dot(f_G, b.findMassCenterLocationInGround(s));
    return V;
  }
  bool dependsOnlyOnPositions() const override { return false; }
  void realizeTopology(State& s) const override {
    sys_->slots.base_motion =
        sys_->forces.allocateDiscreteVariable(s, SimTK::Stage::Instance, new SimTK::Value<const BaseMotion*>(nullptr));
    sys_->slots.command = sys_->forces.allocateDiscreteVariable(s, SimTK::Stage::Dynamics, new SimTK::Value<Vec3>(Vec3(0)));
    sys_->slots.servo_state = sys_->forces.allocateDiscreteVariable(
        s, SimTK::Stage::Dynamics, new SimTK::Value<std::array<ServoState, kNumLegs>>(std::array<ServoState, kNumLegs>{}));
  }

 private:
  const SimbodyModel::System* sys_;
};

// The three servos' position loops on their joints' first coordinate (the same law as the
// fast plant).
class ServoForce : public SimTK::Force::Custom::Implementation {
 public:
  ServoForce(const SimbodyModel::System* sys, const ServoSpec& spec) : sys_(sys), spec_(spec) {}
  void calcForce(const State& s, SimTK::Vector_<SimTK::SpatialVec>&, SimTK::Vector_<Vec3>&,
                 SimTK::Vector& mobility_forces) const override {
    const Vec3& command = SimTK::Value<Vec3>::downcast(sys_->forces.getDiscreteVariable(s, sys_->slots.command)).get();
    const auto& states = SimTK::Value<std::array<ServoState, kNumLegs>>::downcast(
                             sys_->forces.getDiscreteVariable(s, sys_->slots.servo_state))
                             .get();
    for (int i = 0; i < kNumLegs; ++i) {
      const MobilizedBody& c = sys_->crank[i];
      const double tau = servo_torque(spec_, states[i], command[i], c.getOneQ(s, SimTK::MobilizerQIndex(0)),
                                      c.getOneU(s, SimTK::MobilizerUIndex(0)))
                             .torque_Nm;
      c.applyOneMobilityForce(s, SimTK::MobilizerUIndex(0), tau, mobility_forces);
    }
  }
  // The servo is not conservative (saturation, back-EMF); energy checks account for it.
  SimTK::Real calcPotentialEnergy(const State&) const override { return 0.0; }

 private:
  const SimbodyModel::System* sys_;
  ServoSpec spec_;
};

// The base's rotation, prescribed at the acceleration level: udot = w_dot in ground.
class BaseRotation : public SimTK::Motion::Custom::Implementation {
 public:
  explicit BaseRotation(const SimbodyModel::System* sys) : sys_(sys) {}
  SimTK::Motion::Level getLevel(const State&) const override { return SimTK::Motion::Acceleration; }
  void calcPrescribedAcceleration(const State& s, int nu, SimTK::Real* udot) const override {
    const BaseMotion* motion = base_motion_of(sys_->forces, sys_->slots, s);
    const Vec3 a = motion ? sys_->base.getBodyRotation(s) * to_simtk(motion->at(s.getTime()).wdot_B_radps2) : Vec3(0);
    for (int i = 0; i < nu; ++i) udot[i] = a[i];
  }

 private:
  const SimbodyModel::System* sys_;
};

// Compliant ball sockets: a spring from each rod tip to its ball point on the plate, stiffer
// along the rod (the socket in series with the rod's axial stiffness).
class BallSprings : public SimTK::Force::Custom::Implementation {
 public:
  explicit BallSprings(const SimbodyModel::System* sys) : sys_(sys) {}
  void calcForce(const State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces, SimTK::Vector_<Vec3>&,
                 SimTK::Vector&) const override {
    for (int i = 0; i < kNumLegs; ++i) {
      const Vec3 F = sys_->ball_spring_force(s, i);  // rod on plate
      sys_->plate.applyForceToBodyPoint(s, to_simtk(sys_->robot.legs[i].p_PBall_P), F, body_forces);
      sys_->rod[i].applyForceToBodyPoint(s, Vec3(sys_->robot.rod_length_m, 0, 0), -F, body_forces);
    }
  }
  SimTK::Real calcPotentialEnergy(const State& s) const override {
    SimTK::Real V = 0.0;
    for (int i = 0; i < kNumLegs; ++i) {
      const Vec3 F = sys_->ball_spring_force(s, i);
      const Vec3 d = sys_->plate.findStationLocationInGround(s, to_simtk(sys_->robot.legs[i].p_PBall_P)) -
                     sys_->rod[i].findStationLocationInGround(s, Vec3(sys_->robot.rod_length_m, 0, 0));
      V -= 0.5 * SimTK::dot(F, d);
    }
    return V;
  }

 private:
  const SimbodyModel::System* sys_;
};
}  // namespace

SimbodyModel::System::System(const Robot& r, const Payload& p, bool flex) : robot(r), flexible(flex) {
  const MovingMasses masses = MovingMasses::of(robot, p);
  const Structure& st = robot.structure;
  geometry::MassProperties base_mp = geometry::body_mass_properties(robot.base);
  if (base_mp.mass_kg <= 0.0) base_mp = {1.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity() * 1e-3};
  base = MobilizedBody::Ball(matter.Ground(), Transform(), rigid_body(base_mp), Transform());
  SimTK::Motion::Custom(base, new BaseRotation(this));
  const SimTK::Body::Rigid crank_body = rigid_body(masses.crank);  // the crank alone
  const SimTK::Body::Rigid rod_body = rigid_body(masses.rod);

  // The series stiffness of each joint's non-free coordinates (bushing order: the two rotations
  // after the joint's own, then the three translations along the bushing's F axes).
  const bool links = flexible && st.links, joints = flexible && st.joints;
  auto beam = [&](const std::optional<LinkBeam>& b, double length, int which) {
    if (!links) return kRigid;
    const geometry::Section& sec = b->section;
    // which 0: torsion G J / L; 1: the tip moving out of the leg plane, 3 E Iy / L (a cantilever
    // tip force, lumped as a rotational spring at the root). In-plane bending is in series with
    // the joint's own rotation: the servo loop (1000 times softer) or the free elbow pin.
    return which == 0 ? b->shear_Pa * sec.J_m4 / length : 3.0 * b->youngs_Pa * sec.Iy_m4 / length;
  };
  const double shaft_r = joints ? st.servo_shaft.rotational_Nm_per_rad : kRigid;
  const double shaft_t = joints ? st.servo_shaft.translational_N_per_m : kRigid;
  const double elbow_r = joints ? st.elbow.rotational_Nm_per_rad : kRigid;
  const double elbow_t = joints ? st.elbow.translational_N_per_m : kRigid;
  const std::array<double, 5> servo_k = {series({beam(st.crank, robot.crank_length_m, 0), shaft_r}),
                                         series({beam(st.crank, robot.crank_length_m, 1), shaft_r}), shaft_t, shaft_t,
                                         shaft_t};
  const std::array<double, 5> elbow_k = {series({beam(st.rod, robot.rod_length_m, 0), elbow_r}),
                                         series({beam(st.rod, robot.rod_length_m, 1), elbow_r}), elbow_t, elbow_t, elbow_t};
  auto compliant = [](const std::array<double, 5>& k) {
    return std::any_of(k.begin(), k.end(), [](double v) { return std::isfinite(v); });
  };
  std::vector<std::pair<MobilizedBody, std::array<double, 5>>> bushings;

  for (int i = 0; i < kNumLegs; ++i) {
    const Leg& leg = robot.legs[i];
    const Transform X_BF = frame(leg.p_BS_B, leg.crank_zero_B, leg.axis_B);  // the crank frame at angle 0
    if (compliant(servo_k)) {
      crank[i] = MobilizedBody::Bushing(base, Transform(X_BF.R() * axis_first(), X_BF.p()), crank_body,
                                        Transform(axis_first(), Vec3(0)));
      bushings.push_back({crank[i], servo_k});
    } else {
      crank[i] = MobilizedBody::Pin(base, X_BF, crank_body, Transform());
    }
    if (compliant(elbow_k)) {
      rod[i] = MobilizedBody::Bushing(crank[i], Transform(axis_first(), Vec3(robot.crank_length_m, 0, 0)), rod_body,
                                      Transform(axis_first(), Vec3(0)));
      bushings.push_back({rod[i], elbow_k});
    } else {
      rod[i] = MobilizedBody::Pin(crank[i], Transform(Vec3(robot.crank_length_m, 0, 0)), rod_body, Transform());
    }
    if (!flexible) lock[i] = SimTK::Motion::Steady(crank[i], 0.0);
    moving.push_back(crank[i]);
    moving.push_back(rod[i]);
  }
  // Each rotor: J about its Pin's axis (the J/2 about the others only make the inertia valid;
  // a Pin on Ground cannot tilt). Its nominal 1 g sits on the fixed axis, so it never moves and
  // does nothing (Simbody keeps inertia per unit mass, so a body with inertia needs a mass);
  // it is not among the moving bodies, so neither gravity nor the base's field acts on it.
  has_rotor = masses.rotor_inertia_kgm2 > 0.0;
  if (has_rotor) {
    const double J = masses.rotor_inertia_kgm2;
    const SimTK::Body::Rigid rotor_body(SimTK::MassProperties(1e-3, Vec3(0), SimTK::Inertia(0.5 * J, 0.5 * J, J)));
    for (int i = 0; i < kNumLegs; ++i) {
      rotor[i] = MobilizedBody::Pin(matter.Ground(), Transform(), rotor_body, Transform());
      SimTK::Vector coefficients(3);
      coefficients[0] = 1.0, coefficients[1] = -1.0, coefficients[2] = 0.0;
      SimTK::Array_<SimTK::MobilizedBodyIndex> bodies{rotor[i].getMobilizedBodyIndex(), crank[i].getMobilizedBodyIndex()};
      SimTK::Array_<SimTK::MobilizerQIndex> coords{SimTK::MobilizerQIndex(0), SimTK::MobilizerQIndex(0)};
      SimTK::Constraint::CoordinateCoupler(matter, new SimTK::Function::Linear(coefficients), bodies, coords);
    }
  }
  plate = MobilizedBody::Free(base, Transform(), rigid_body(masses.plate), Transform());
  moving.push_back(plate);
  if (p.mass_kg > 0.0) {
    geometry::MassProperties q{p.mass_kg, Eigen::Vector3d::Zero(), p.I_Q_P};
    payload = MobilizedBody::Weld(plate, Transform(to_simtk(p.p_PQ_P)), rigid_body(q), Transform());
    has_payload = true;
    moving.push_back(payload);
  }
  ball_constraint = !joints;
  if (ball_constraint) {
    for (int i = 0; i < kNumLegs; ++i) {
      ball[i] = SimTK::Constraint::Ball(rod[i], Vec3(robot.rod_length_m, 0, 0), plate, to_simtk(robot.legs[i].p_PBall_P));
    }
  } else {
    k_ball_across = st.ball.translational_N_per_m;
    const geometry::Section* rod_sec = links ? &st.rod->section : nullptr;
    k_ball_along_rod = series({k_ball_across, rod_sec ? st.rod->youngs_Pa * rod_sec->area_m2 / robot.rod_length_m : kRigid});
    ball_springs = SimTK::Force::Custom(forces, new BallSprings(this));
    structural.push_back(ball_springs);
  }
  // Each bushing coordinate after the first: a spring with the members' series stiffness, or
  // held where they are all rigid.
  for (auto& [mobod, k] : bushings) {
    for (int c = 0; c < 5; ++c) {
      if (std::isfinite(k[c])) {
        structural.push_back(SimTK::Force::MobilityLinearSpring(forces, mobod, SimTK::MobilizerQIndex(c + 1), k[c], 0.0));
      } else {
        SimTK::Constraint::ConstantCoordinate(mobod, SimTK::MobilizerQIndex(c + 1), 0.0);
      }
    }
  }
  field = SimTK::Force::Custom(forces, new FieldForce(this));
  servo_spec = robot.servo;
  if (flexible) servo_spec.deadband_us = 0.0, servo_spec.backlash_rad = 0.0;
  servo = SimTK::Force::Custom(forces, new ServoForce(this, servo_spec));
  system.realizeTopology();
  driven_state = system.getDefaultState();
  if (flexible) matter.setUseEulerAngles(driven_state, true);  // q and u line up for linearisation
  if (!flexible) {
    locked_state = system.getDefaultState();
    servo.disable(locked_state);
    system.realizeModel(locked_state);
    for (int i = 0; i < kNumLegs; ++i) lock[i].disable(driven_state);
  }
  system.realizeModel(driven_state);
}

State SimbodyModel::System::state_at(const Configuration& c, bool driven, const BaseMotion* motion) const {
  if (!driven && flexible) throw std::logic_error("a flexible system has no locked state");
  State s = driven ? driven_state : locked_state;
  SimTK::Value<const BaseMotion*>::updDowncast(forces.updDiscreteVariable(s, slots.base_motion)).upd() = motion;
  base.setQToFitRotation(s, Rotation(0.0, SimTK::ZAxis));  // identity (the default constructor trips GCC 12's -Warray-bounds in Simbody's headers)
  for (int i = 0; i < kNumLegs; ++i) {
    crank[i].setOneQ(s, SimTK::MobilizerQIndex(0), c.servo_rad[i]);
    rod[i].setOneQ(s, SimTK::MobilizerQIndex(0), c.elbow_rad[i]);
    if (has_rotor) rotor[i].setOneQ(s, SimTK::MobilizerQIndex(0), c.servo_rad[i]);
  }
  // The Free mobilizer's q may hold a quaternion: set the whole transform, never one entry.
  plate.setQToFitTransform(s, Transform(Rotation(to_simtk(c.plate.R_BP), true), to_simtk(c.plate.p_BP_B)));
  system.realize(s, SimTK::Stage::Instance);
  return s;
}

void SimbodyModel::System::set_command(State& s, const Eigen::Vector3d& c) const {
  SimTK::Value<Vec3>::updDowncast(forces.updDiscreteVariable(s, slots.command)).upd() = to_simtk(c);
}

void SimbodyModel::System::set_servo_states(State& s, const std::array<ServoState, kNumLegs>& states) const {
  SimTK::Value<std::array<ServoState, kNumLegs>>::updDowncast(forces.updDiscreteVariable(s, slots.servo_state)).upd() = states;
}

Vec3 SimbodyModel::System::ball_spring_force(const State& s, int i) const {
  // d: from the rod tip to the ball point on the plate; the spring pulls the plate back.
  const Vec3 tip = rod[i].findStationLocationInGround(s, Vec3(robot.rod_length_m, 0, 0));
  const Vec3 d = plate.findStationLocationInGround(s, to_simtk(robot.legs[i].p_PBall_P)) - tip;
  const Vec3 along = rod[i].getBodyRotation(s).x();
  const Vec3 d_along = SimTK::dot(d, along) * along;
  return -(k_ball_along_rod * d_along + k_ball_across * (d - d_along));
}

void SimbodyModel::System::set_speeds(State& s, const Eigen::Vector3d& servo_rate, const Eigen::Vector3d& w_base_B) const {
  system.realize(s, SimTK::Stage::Position);
  const Rotation R_GB = base.getBodyRotation(s);
  base.setUToFitAngularVelocity(s, R_GB * to_simtk(w_base_B));  // (this invalidates Position)
  for (int i = 0; i < kNumLegs; ++i) crank[i].setOneU(s, SimTK::MobilizerUIndex(0), servo_rate[i]);
  system.realize(s, SimTK::Stage::Position);
  // The rods and the plate take the speeds that keep the loops closed: G u = 0 split into the
  // known (base, cranks) and unknown (rods, plate) columns.
  SimTK::Matrix G;
  matter.calcG(s, G);
  std::vector<int> unknown;
  for (int i = 0; i < kNumLegs; ++i) unknown.push_back(rod[i].getFirstUIndex(s));
  if (has_rotor)
    for (int i = 0; i < kNumLegs; ++i) unknown.push_back(rotor[i].getFirstUIndex(s));
  for (int k = 0; k < 6; ++k) unknown.push_back(plate.getFirstUIndex(s) + k);
  Eigen::MatrixXd Gu(G.nrow(), unknown.size());
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(G.nrow());
  const SimTK::Vector& u = s.getU();
  for (int r = 0; r < G.nrow(); ++r) {
    for (std::size_t k = 0; k < unknown.size(); ++k) Gu(r, k) = G(r, unknown[k]);
    for (int c = 0; c < G.ncol(); ++c) {
      if (std::find(unknown.begin(), unknown.end(), c) == unknown.end()) rhs[r] -= G(r, c) * u[c];
    }
  }
  const Eigen::VectorXd x = Gu.fullPivLu().solve(rhs);
  SimTK::Vector& uu = s.updU();
  for (std::size_t k = 0; k < unknown.size(); ++k) uu[unknown[k]] = x[k];
}

JointReactions SimbodyModel::System::reactions(const State& s) const {
  SimTK::Vector_<SimTK::SpatialVec> r;
  matter.calcMobilizerReactionForces(s, r);
  const Rotation R_BG = ~base.getBodyRotation(s);
  const auto in_B = [&](const Vec3& v) { return to_eigen(R_BG * v); };
  JointReactions out;
  for (int i = 0; i < kNumLegs; ++i) {
    // Pins and bushings: the reaction on the child at M (the body origin), in Ground.
    JointReaction& servo_j = out[joint_id(i, JointType::kServo)];
    servo_j.id = joint_id(i, JointType::kServo);
    servo_j.p_BJ_B = in_B(crank[i].getBodyOriginLocation(s));
    servo_j.axis_B = in_B(crank[i].getBodyRotation(s).z());
    servo_j.moment_B_Nm = in_B(r[crank[i].getMobilizedBodyIndex()][0]);
    servo_j.force_B_N = in_B(r[crank[i].getMobilizedBodyIndex()][1]);
    JointReaction& elbow = out[joint_id(i, JointType::kElbow)];
    elbow.id = joint_id(i, JointType::kElbow);
    elbow.p_BJ_B = in_B(rod[i].getBodyOriginLocation(s));
    elbow.axis_B = in_B(rod[i].getBodyRotation(s).z());
    elbow.moment_B_Nm = in_B(r[rod[i].getMobilizedBodyIndex()][0]);
    elbow.force_B_N = in_B(r[rod[i].getMobilizedBodyIndex()][1]);
    // Ball: Simbody reports the constraint force on body 2 (the plate) in the plate frame with
    // the sign of a constraint force, i.e. minus what the rod exerts (pinned by tests against
    // plate equilibrium). A compliant socket's force is its spring's.
    JointReaction& b = out[joint_id(i, JointType::kBall)];
    b.id = joint_id(i, JointType::kBall);
    const Transform& X_GP = plate.getBodyTransform(s);
    b.p_BJ_B = in_B(X_GP * to_simtk(robot.legs[i].p_PBall_P));
    b.force_B_N = ball_constraint ? -in_B(X_GP.R() * ball[i].getBallReactionForceOnBody2(s)) : in_B(ball_spring_force(s, i));
  }
  return out;
}

Configuration SimbodyModel::System::configuration(const State& s) const {
  Configuration c;
  for (int i = 0; i < kNumLegs; ++i) {
    c.servo_rad[i] = crank[i].getOneQ(s, SimTK::MobilizerQIndex(0));
    c.elbow_rad[i] = rod[i].getOneQ(s, SimTK::MobilizerQIndex(0));
  }
  const Transform& X_BP = plate.getMobilizerTransform(s);  // F is the base frame
  c.plate.p_BP_B = to_eigen(X_BP.p());
  c.plate.R_BP = to_eigen(X_BP.R());
  return c;
}

// ---- The model -----------------------------------------------------------------------------

struct SimbodyModel::Impl {
  Robot robot;
  Kinematics kinematics;
  mutable std::mutex mutex;
  struct Entry {
    Payload payload;
    bool flexible;
    std::unique_ptr<System> system;
  };
  mutable std::vector<Entry> systems;
  explicit Impl(const Robot& r) : robot(r), kinematics(r) {}
};

SimbodyModel::SimbodyModel(const Robot& robot) : impl_(std::make_unique<Impl>(robot)) {
  const System& sys = system_for(Payload{});
  // Mobility from the rank of the constraint Jacobian at home (the base's columns excluded:
  // the base is prescribed).
  State s = sys.state_at(impl_->kinematics.forward(Eigen::Vector3d::Zero()).config, false, nullptr);
  sys.system.realize(s, SimTK::Stage::Position);
  SimTK::Matrix G;
  sys.matter.calcG(s, G);
  const int first = sys.base.getNumU(s);
  Eigen::MatrixXd Ge(G.nrow(), G.ncol() - first);
  for (int i = 0; i < G.nrow(); ++i)
    for (int j = first; j < G.ncol(); ++j) Ge(i, j - first) = G(i, j);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Ge);
  // Rank tolerance: singular values below 1e-9 of the largest are numerically zero (the
  // entries of G are O(1) and O(0.05 m); round-off is ~1e-16 of them).
  svd.setThreshold(1e-9);
  topology_.links = 2 + 2 * kNumLegs;
  topology_.revolute_joints = 2 * kNumLegs;
  topology_.ball_joints = kNumLegs;
  topology_.mobilities = static_cast<int>(Ge.cols());
  topology_.constraint_equations = static_cast<int>(Ge.rows());
  topology_.constraint_rank = static_cast<int>(svd.rank());
  topology_.dof = topology_.mobilities - topology_.constraint_rank;
  const int J = topology_.revolute_joints + topology_.ball_joints;
  topology_.gruebler_dof =
      6 * (topology_.links - 1 - J) + topology_.revolute_joints * 1 + topology_.ball_joints * 3;
}

SimbodyModel::~SimbodyModel() = default;

const Robot& SimbodyModel::robot() const { return impl_->robot; }
const Kinematics& SimbodyModel::kinematics() const { return impl_->kinematics; }

const SimbodyModel::System& SimbodyModel::system_for(const Payload& payload, bool flexible) const {
  // Mass properties and topology are fixed when a Simbody system is built: one system per
  // payload and kind.
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  for (const auto& e : impl_->systems)
    if (e.payload == payload && e.flexible == flexible) return *e.system;
  impl_->systems.push_back({payload, flexible, std::make_unique<System>(impl_->robot, payload, flexible)});
  return *impl_->systems.back().system;
}

StaticSolution SimbodyModel::solve_static(const Configuration& config, const StaticLoad& load) const {
  const System& m = system_for(load.payload);
  const BaseMotion field = BaseMotion::constant(-load.gravity_B_mps2);
  State s = m.state_at(config, false, &field);
  m.system.realize(s, SimTK::Stage::Position);  // the plate point's location is needed below
  m.discrete.clearAllBodyForces(s);
  m.discrete.addForceToBodyPoint(s, m.plate, Vec3(0), to_simtk(load.plate_force_B_N));
  m.system.realize(s, SimTK::Stage::Acceleration);

  StaticSolution out;
  out.constraint_error_m = s.getQErr().size() ? SimTK::max(SimTK::abs(s.getQErr())) : 0.0;
  out.joints = m.reactions(s);
  SimTK::Vector motion_forces;
  m.matter.findMotionForces(s, motion_forces);
  // Motion multipliers are minus the torque the servo applies to its crank.
  for (int i = 0; i < kNumLegs; ++i) out.servo_torque_Nm[i] = -m.crank[i].getOneFromUPartition(s, 0, motion_forces);
  SimTK::Vector_<SimTK::SpatialVec> reactions;
  m.matter.calcMobilizerReactionForces(s, reactions);
  const SimTK::SpatialVec& fr = reactions[m.plate.getMobilizedBodyIndex()];
  out.plate_free_reaction << to_eigen(fr[0]), to_eigen(fr[1]);
  return out;
}

DynamicSolution SimbodyModel::solve_dynamics(const Configuration& config, const Eigen::Vector3d& servo_rate,
                                             const Eigen::Vector3d& command, const BaseState& base,
                                             const Payload& payload, const Eigen::Vector3d& plate_force) const {
  const System& m = system_for(payload);
  // A base motion that has this state at t = 0: its rate changes by w_dot over one second.
  BaseSample a, b;
  a.f_B_mps2 = b.f_B_mps2 = base.f_B_mps2;
  a.w_B_radps = base.w_B_radps;
  b.t_s = 1.0;
  b.w_B_radps = base.w_B_radps + base.wdot_B_radps2;
  const BaseMotion motion = BaseMotion::from_samples({a, b}, "instant");
  State s = m.state_at(config, true, &motion);
  m.set_command(s, command);
  m.set_speeds(s, servo_rate, base.w_B_radps);
  m.system.realize(s, SimTK::Stage::Position);
  m.discrete.clearAllBodyForces(s);
  m.discrete.addForceToBodyPoint(s, m.plate, Vec3(0), to_simtk(plate_force));
  m.system.realize(s, SimTK::Stage::Acceleration);
  DynamicSolution out;
  for (int i = 0; i < kNumLegs; ++i) {
    out.servo_accel_radps2[i] = m.crank[i].getOneUDot(s, SimTK::MobilizerUIndex(0));
    out.servo_torque_Nm[i] = servo_torque(impl_->robot.servo, command[i], config.servo_rad[i], servo_rate[i]).torque_Nm;
    out.gear_torque_Nm[i] = out.servo_torque_Nm[i] - impl_->robot.servo.rotor_inertia_kgm2 * out.servo_accel_radps2[i];
  }
  out.joints = m.reactions(s);
  const SimTK::Vector& udot = s.getUDot();
  const int k = m.plate.getFirstUIndex(s);
  out.alpha_BP_B = {udot[k], udot[k + 1], udot[k + 2]};
  out.a_BP_B = {udot[k + 3], udot[k + 4], udot[k + 5]};
  return out;
}

double SimbodyModel::kinetic_energy_J(const Configuration& config, const Eigen::Vector3d& servo_rate,
                                      const Payload& payload) const {
  const System& m = system_for(payload);
  State s = m.state_at(config, true, nullptr);
  m.set_speeds(s, servo_rate, Eigen::Vector3d::Zero());
  m.system.realize(s, SimTK::Stage::Velocity);
  return m.matter.calcKineticEnergy(s);
}

PlatePose SimbodyModel::assemble_with_simbody(const Eigen::Vector3d& servo_rad, const Configuration& guess) const {
  const System& m = system_for(Payload{});
  State s = m.state_at(guess, false, nullptr);
  for (int i = 0; i < kNumLegs; ++i) m.crank[i].setOneQ(s, 0, servo_rad[i]);
  SimTK::Assembler assembler(m.system);
  assembler.setSystemConstraintsWeight(1);
  assembler.setAccuracy(1e-13);
  assembler.lockMobilizer(m.base.getMobilizedBodyIndex());
  for (int i = 0; i < kNumLegs; ++i) assembler.lockMobilizer(m.crank[i].getMobilizedBodyIndex());
  assembler.initialize(s);
  assembler.assemble();
  s = assembler.getInternalState();
  m.system.realize(s, SimTK::Stage::Position);
  return m.configuration(s).plate;
}

// ---- The Simbody simulator -----------------------------------------------------------------

namespace {
class SimbodySimulator final : public Simulator {
 public:
  SimbodySimulator(const SimbodyModel::System& sys, const Robot& robot, const SimSetup& setup)
      : sys_(sys), robot_(robot), setup_(setup), frames_(robot.servo.frame_hz, setup.t0_s, setup.initial_command_rad),
        integ_(sys.system) {
    State s = sys.state_at(setup.initial, true, setup.base.get());
    s.setTime(setup.t0_s);
    sys_.set_command(s, setup.initial_command_rad);
    sys.set_speeds(s, setup.initial_rate_radps, setup.base->at(setup.t0_s).w_B_radps);
    integ_.setAccuracy(setup.relative_tolerance);
    integ_.setConstraintTolerance(1e-10);
    integ_.setProjectEveryStep(false);
    integ_.setReturnEveryInternalStep(false);
    integ_.initialize(s);
  }

  void set_command(const Eigen::Vector3d& command) override { frames_.set_pending(command); }

  void set_servo_condition(int leg, ServoCondition condition) override {
    if (states_[leg].condition == condition) return;
    State s = integ_.getState();
    states_[leg].condition = condition;
    states_[leg].jam_angle_rad = sys_.crank[leg].getOneQ(s, SimTK::MobilizerQIndex(0));
    sys_.set_servo_states(s, states_);
    steps_before_ += integ_.getNumStepsTaken();
    integ_.initialize(s);
  }
  ServoState servo_state(int leg) const override { return states_[leg]; }

  bool advance_to(double t_end) override {
    if (!error_.empty()) return false;
    try {
      constexpr double kTimeTolerance_s = 1e-10;  // as the fast plant: equal times in their last bits
      while (integ_.getTime() < t_end - kTimeTolerance_s) {
        if (frames_.next_boundary_s() <= integ_.getTime() + kTimeTolerance_s) {
          if (frames_.latch()) {
            State s = integ_.getState();
            sys_.set_command(s, frames_.held());
            steps_before_ += integ_.getNumStepsTaken();  // a restart zeroes the count
            integ_.initialize(s);  // a single-step method restarts at no cost
          }
          continue;
        }
        const double target = std::min(t_end, frames_.next_boundary_s());
        while (integ_.getTime() < target) {
          const SimTK::Integrator::SuccessfulStepStatus status = integ_.stepTo(target);
          if (status == SimTK::Integrator::EndOfSimulation) {
            error_ = fmt::format("the Simbody integrator stopped at t = {:.4f} s: {}", integ_.getTime(),
                                 SimTK::Integrator::getTerminationReasonString(integ_.getTerminationReason()));
            return false;
          }
        }
      }
    } catch (const std::exception& e) {
      error_ = fmt::format("the Simbody plant failed at t = {:.4f} s: {}", integ_.getTime(), e.what());
      return false;
    }
    return true;
  }

  double time_s() const override { return integ_.getTime(); }
  const std::string& error() const override { return error_; }
  long steps() const override { return steps_before_ + integ_.getNumStepsTaken(); }

  SimSample sample(bool reactions) const override {
    // The integrator's state is realized through Acceleration at a step's end; an interpolated
    // one may not be (then a copy is realized).
    std::optional<State> copy;
    if (integ_.getState().getSystemStage() < SimTK::Stage::Acceleration) {
      copy = integ_.getState();
      sys_.system.realize(*copy, SimTK::Stage::Acceleration);
    }
    const State& s = copy ? *copy : integ_.getState();
    SimSample out;
    out.t_s = s.getTime();
    out.config = sys_.configuration(s);
    out.command_rad = frames_.held();
    for (int i = 0; i < kNumLegs; ++i) {
      out.servo_rate_radps[i] = sys_.crank[i].getOneU(s, SimTK::MobilizerUIndex(0));
      out.servo_accel_radps2[i] = sys_.crank[i].getOneUDot(s, SimTK::MobilizerUIndex(0));
      const ServoTorque t =
          servo_torque(robot_.servo, states_[i], out.command_rad[i], out.config.servo_rad[i], out.servo_rate_radps[i]);
      out.servo_torque_Nm[i] = t.torque_Nm;
      out.gear_torque_Nm[i] = t.torque_Nm - robot_.servo.rotor_inertia_kgm2 * out.servo_accel_radps2[i];
      out.saturated[i] = t.saturated;
    }
    if (reactions) out.joints = sys_.reactions(s);
    out.base = setup_.base->at(out.t_s);
    const SimTK::Vector& u = s.getU();
    const SimTK::Vector& udot = s.getUDot();
    const int k = sys_.plate.getFirstUIndex(s);
    // The plate's Free mobilizer: u = [w; v] of the plate in the base frame, udot their rates.
    out.plate.w_BP_B = {u[k], u[k + 1], u[k + 2]};
    out.plate.v_BP_B = {u[k + 3], u[k + 4], u[k + 5]};
    out.plate.alpha_BP_B = {udot[k], udot[k + 1], udot[k + 2]};
    out.plate.a_BP_B = {udot[k + 3], udot[k + 4], udot[k + 5]};
    out.plate.w_abs_B = out.base.w_B_radps + out.plate.w_BP_B;
    return out;
  }

 private:

  const SimbodyModel::System& sys_;
  const Robot& robot_;
  SimSetup setup_;
  ServoFrames frames_;
  std::array<ServoState, kNumLegs> states_{};
  SimTK::RungeKuttaMersonIntegrator integ_;
  std::string error_;
  long steps_before_ = 0;
};
}  // namespace

std::unique_ptr<Simulator> SimbodyModel::simulator(const SimSetup& setup) const {
  if (!setup.base) throw std::invalid_argument("SimSetup.base is required");
  return std::make_unique<SimbodySimulator>(system_for(setup.payload), impl_->robot, setup);
}

}  // namespace stewie::dynamics
