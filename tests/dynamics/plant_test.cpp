// The plant against independent answers: the Eigen kernels against Simbody (two formulations
// of the same mechanics), energy balance, closed-form frequencies and speeds, and the servo's
// limits.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "dynamics/equilibrium.h"
#include "dynamics/servo_model.h"
#include "geometry/units.h"
#include "loads/statics/quasi_static.h"
#include "tests/test_support.h"

namespace stewie::dynamics {
namespace {
using Eigen::Vector3d;
using testing::reference_plant;
using testing::reference_robot;
using units::deg_to_rad;

// Random reachable configurations of a robot, with a fixed seed.
std::vector<Configuration> random_configurations(const Kinematics& kin, int n, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> tilt(-deg_to_rad(8), deg_to_rad(8)), heave(-0.005, 0.005);
  std::vector<Configuration> out;
  while (static_cast<int>(out.size()) < n) {
    const KinematicsResult r = kin.inverse(tilt(rng), tilt(rng), heave(rng));
    if (r.ok) out.push_back(r.config);
  }
  return out;
}

Payload offset_payload() {
  Payload p;
  p.mass_kg = 0.612;
  p.p_PQ_P = Vector3d(0.004, -0.003, 0.025);  // 25 mm above the plate point, a little off-centre
  p.I_Q_P = Eigen::Vector3d(4e-4, 5e-4, 3e-4).asDiagonal();
  p.I_Q_P(0, 1) = p.I_Q_P(1, 0) = 2e-5;
  return p;
}

// ---- Statics: the Eigen kernel against Simbody ------------------------------------------

TEST(Plant, ReactionKernelMatchesSimbodyStatics) {
  // Same statics, two formulations: a 9x9 solve on our own free bodies, and Simbody's
  // constrained multibody solve. Round-off is ~1e-15 of the loads; 1e-9 is the golden tolerance.
  const Plant& plant = reference_plant();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> g(-150, 150);
  for (const Configuration& c : random_configurations(plant.kinematics(), 25)) {
    for (const Payload& p : {Payload::point(0.612), offset_payload()}) {
      StaticLoad load;
      load.gravity_B_mps2 = Vector3d(g(rng), g(rng), g(rng));
      load.plate_force_B_N = Vector3d(g(rng), g(rng), g(rng)) * 0.2;
      load.payload = p;
      const StaticSolution ref = plant.simbody().solve_static(c, load);
      const ReactionSolution fast =
          solve_reactions(JointGeometry::of(plant.kinematics(), c),
                          static_loads(MovingMasses::of(plant.robot(), p), plant.kinematics().body_poses(c),
                                       load.gravity_B_mps2, load.plate_force_B_N));
      double scale = 0.0;
      for (const auto& j : ref.joints) scale = std::max(scale, j.force_B_N.norm());
      for (int k = 0; k < kNumJoints; ++k) {
        EXPECT_LT((fast.joints[k].force_B_N - ref.joints[k].force_B_N).norm(), 1e-9 * scale) << joint_name(k);
        EXPECT_LT((fast.joints[k].moment_B_Nm - ref.joints[k].moment_B_Nm).norm(), 1e-9 * scale * 0.05) << joint_name(k);
      }
      EXPECT_LT((fast.servo_torque_Nm - ref.servo_torque_Nm).cwiseAbs().maxCoeff(), 1e-9 * scale * 0.05);
    }
  }
}

// ---- Dynamics: the reduced model against Simbody -----------------------------------------

TEST(Plant, ReducedModelMatchesSimbodyForwardDynamics) {
  // At random states (servo rates up to 6 rad/s, commands off the pose, a spinning and
  // accelerating base, a 12 g boost sideways), the reduced model's accelerations and joint
  // forces equal Simbody's. Both are exact; the constraint solves round off at ~1e-13 of the
  // accelerations, so 1e-9 relative is generous.
  const Plant& plant = reference_plant();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  int n = 0;
  for (const Configuration& c : random_configurations(plant.kinematics(), 20, 5)) {
    const Payload p = (n++ % 2) ? offset_payload() : Payload::point(0.3);
    BaseState base;
    base.f_B_mps2 = Vector3d(20 * u(rng), 20 * u(rng), 9.81 * 12 + 10 * u(rng));  // about 12 g: any load will do
    base.w_B_radps = Vector3d(3 * u(rng), 3 * u(rng), 6 * u(rng));
    base.wdot_B_radps2 = Vector3d(30 * u(rng), 30 * u(rng), 30 * u(rng));
    const Vector3d qd(6 * u(rng), 6 * u(rng), 6 * u(rng));
    const Vector3d command = c.servo_rad + Vector3d(0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng));
    const DynamicSolution ref = plant.simbody().solve_dynamics(c, qd, command, base, p, Vector3d::Zero());

    const MovingMasses masses = MovingMasses::of(plant.robot(), p);
    PlatePose warm = c.plate;
    MechanismKinematics k;
    ASSERT_TRUE(plant.reduced().evaluate(masses, c.servo_rad, qd, &warm, &k));
    const Vector3d qdd = plant.reduced().accelerations(k, base, ref.servo_torque_Nm, Vector3d::Zero());
    const double a_scale = ref.servo_accel_radps2.cwiseAbs().maxCoeff();
    EXPECT_LT((qdd - ref.servo_accel_radps2).cwiseAbs().maxCoeff(), 1e-9 * a_scale) << qdd.transpose() << " vs "
                                                                                     << ref.servo_accel_radps2.transpose();
    const PlateMotion m = plant.reduced().plate_motion(k, base, qdd);
    EXPECT_LT((m.a_BP_B - ref.a_BP_B).norm(), 1e-9 * (ref.a_BP_B.norm() + 1.0));
    EXPECT_LT((m.alpha_BP_B - ref.alpha_BP_B).norm(), 1e-9 * (ref.alpha_BP_B.norm() + 1.0));
    const ReactionSolution fast = solve_reactions(JointGeometry::of(plant.kinematics(), k.config),
                                                  plant.reduced().inertial_loads(k, base, qdd, Vector3d::Zero()));
    double f_scale = 0.0;
    for (const auto& j : ref.joints) f_scale = std::max(f_scale, j.force_B_N.norm());
    for (int j = 0; j < kNumJoints; ++j) {
      EXPECT_LT((fast.joints[j].force_B_N - ref.joints[j].force_B_N).norm(), 1e-9 * f_scale) << joint_name(j);
    }
    // The kernel's servo torque (what the crank alone needs, the rotor not being part of it) is
    // the output shaft's: the servo law's torque less the rotor's inertia torque J qddot.
    EXPECT_LT((fast.servo_torque_Nm - ref.gear_torque_Nm).cwiseAbs().maxCoeff(), 1e-9 * f_scale * 0.05);
    EXPECT_LT((fast.servo_torque_Nm + masses.rotor_inertia_kgm2 * qdd - ref.servo_torque_Nm).cwiseAbs().maxCoeff(),
              1e-9 * f_scale * 0.05);
  }
}

TEST(Plant, MassMatrixAndKineticEnergyAgreeWithSimbody) {
  const Plant& plant = reference_plant();
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-4, 4);
  for (const Configuration& c : random_configurations(plant.kinematics(), 10, 9)) {
    const Vector3d qd(u(rng), u(rng), u(rng));
    const Payload p = offset_payload();
    MechanismKinematics k;
    PlatePose warm = c.plate;
    ASSERT_TRUE(plant.reduced().evaluate(MovingMasses::of(plant.robot(), p), c.servo_rad, qd, &warm, &k));
    Eigen::Matrix3d M;
    Vector3d h;
    plant.reduced().dynamics_terms(k, BaseState{}, Vector3d::Zero(), &M, &h);
    EXPECT_LT((M - M.transpose()).norm(), 1e-15 * M.norm());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(M).eigenvalues().minCoeff(), 0.0);
    const double T = plant.reduced().kinetic_energy_J(k);
    EXPECT_NEAR(T, 0.5 * qd.dot(M * qd), 1e-12 * T);
    EXPECT_NEAR(T, plant.simbody().kinetic_energy_J(c, qd, p), 1e-9 * T);
  }
}

// ---- Closed-form cases on simulated transients --------------------------------------------

// An ideal servo: a linear spring of stiffness k with no saturation, dead band, damping or
// speed limit, and no rotor: what energy and frequency checks need.
ServoSpec spring_servo(double k) {
  ServoSpec s = sg90_servo();
  s.stall_torque_Nm = 1e6;
  s.no_load_speed_radps = std::numeric_limits<double>::infinity();
  s.position_gain_Nm_per_rad = k;
  s.damping_Nms_per_rad = 0.0;
  s.deadband_us = 0.0;
  s.rotor_inertia_kgm2 = 0.0;
  return s;
}

std::shared_ptr<const BaseMotion> constant_g(const Vector3d& n_g) {
  return std::make_shared<const BaseMotion>(BaseMotion::constant(-n_g * units::kStandardGravity_mps2));
}

class BothPlants : public ::testing::TestWithParam<PlantKind> {};

TEST_P(BothPlants, EnergyIsConservedWithoutDampingOrActuationLosses) {
  // Springs for servos, 1 g, the mechanism set swinging: kinetic + field + spring energy stays
  // constant. Each integrator runs at 1e-10 relative; over 0.5 s (about 2000 steps) its global
  // error bounds the drift at a few 1e-6 of the kinetic energy (measured: Simbody's RKM 1e-7,
  // CVODE's BDF 5e-6). 2e-5 allows that; a wrong inertia or Coriolis term moves the energy by
  // tens of percent in one cycle.
  const Robot robot = testing::stewie_like(0.013, 0.007, 0.053, spring_servo(3.0)).build();
  const Plant plant(robot);
  SimSetup setup;
  setup.payload = Payload::point(0.2);
  setup.base = constant_g({0, 0, -1});
  setup.initial = plant.kinematics().inverse(0.0, 0.0, 0.0).config;
  setup.initial_command_rad = Vector3d::Zero();
  setup.initial_rate_radps = Vector3d(2.0, -1.0, 0.5);
  setup.relative_tolerance = 1e-10;
  setup.angle_tolerance_rad = 1e-12;
  auto sim = plant.simulator(GetParam(), setup);
  const MovingMasses masses = MovingMasses::of(robot, setup.payload);
  const Vector3d f = setup.base->at(0).f_B_mps2;
  auto energy = [&](const SimSample& s) {
    MechanismKinematics k;
    PlatePose warm = s.config.plate;
    EXPECT_TRUE(plant.reduced().evaluate(masses, s.config.servo_rad, s.servo_rate_radps, &warm, &k));
    const Vector3d e = s.config.servo_rad - s.command_rad;
    return plant.reduced().kinetic_energy_J(k) + plant.reduced().potential_energy_J(k, f) + 0.5 * 3.0 * e.squaredNorm();
  };
  const SimSample s0 = sim->sample();
  const double E0 = energy(s0);
  MechanismKinematics k0;
  PlatePose warm = s0.config.plate;
  plant.reduced().evaluate(masses, s0.config.servo_rad, s0.servo_rate_radps, &warm, &k0);
  const double T0 = plant.reduced().kinetic_energy_J(k0);
  double worst = 0.0;
  for (int i = 1; i <= 50; ++i) {
    ASSERT_TRUE(sim->advance_to(0.01 * i)) << sim->error();
    worst = std::max(worst, std::abs(energy(sim->sample()) - E0));
  }
  EXPECT_LT(worst, 2e-5 * T0) << "energy drift " << worst << " J of " << T0 << " J kinetic";
}

TEST_P(BothPlants, HeaveFrequencyMatchesTheHandFormulaForLightLinks) {
  // Light links (1 mg cranks and rods), no rotor, no gravity: at home the rods are vertical
  // and the cranks horizontal, so a heave dz turns each crank by dz / r and the three servo
  // springs give a heave stiffness 3 k / r^2: f = sqrt(3 k / (r^2 m)) / (2 pi).
  const double k = 3.0, m = 0.5, r = 0.015;
  const Robot robot = testing::stewie_like(1e-6, 1e-6, m, spring_servo(k)).build();
  const Plant plant(robot);
  SimSetup setup;
  setup.base = constant_g({0, 0, 0});
  setup.initial = plant.kinematics().inverse(0.0, 0.0, 0.0).config;
  setup.initial_command_rad = plant.kinematics().inverse(0.0, 0.0, 1e-5).config.servo_rad;  // a 10 um step
  setup.relative_tolerance = 1e-10;
  setup.angle_tolerance_rad = 1e-13;
  auto sim = plant.simulator(GetParam(), setup);
  const double z_eq = plant.kinematics().inverse(0.0, 0.0, 1e-5).config.plate.p_BP_B.z();
  // Upward zero crossings of z - z_eq, linearly interpolated.
  std::vector<double> crossings;
  double t_prev = 0.0, e_prev = sim->sample().config.plate.p_BP_B.z() - z_eq;
  for (int i = 1; i <= 4000; ++i) {
    const double t = i * 5e-5;
    ASSERT_TRUE(sim->advance_to(t)) << sim->error();
    const double e = sim->sample().config.plate.p_BP_B.z() - z_eq;
    if (e_prev < 0 && e >= 0) crossings.push_back(t_prev + (t - t_prev) * (-e_prev) / (e - e_prev));
    t_prev = t, e_prev = e;
  }
  ASSERT_GE(crossings.size(), 4u);
  const double period = (crossings.back() - crossings.front()) / (crossings.size() - 1);
  const double hand = std::sqrt(3.0 * k / (r * r * m)) / (2.0 * units::kPi);
  // The links' 1 mg and the interpolation of crossings sampled at 50 us: 1e-3 relative.
  EXPECT_NEAR(1.0 / period, hand, 1e-3 * hand) << "measured " << 1.0 / period << " Hz, hand " << hand << " Hz";
}

TEST_P(BothPlants, AnUnloadedSixtyDegreeStepTakesAtLeastTheSpeedLimit) {
  // SG-90: 0.1 s / 60 deg. With no load the torque-speed line caps the speed at the no-load
  // speed, so the step takes at least 0.1 s; and the servo does get close to that speed. The
  // mechanism's inertia changes along the stroke (the rods swing through vertical), and that
  // exchange of momentum lets the cranks overrun the no-load speed by under 0.1 %: 1 % bounds it.
  const Robot robot = testing::stewie_like().build();
  const Plant plant(robot);
  SimSetup setup;
  setup.base = constant_g({0, 0, 0});
  setup.initial = plant.kinematics().forward(Vector3d::Constant(deg_to_rad(-30))).config;
  setup.initial_command_rad = Vector3d::Constant(deg_to_rad(-30));
  auto sim = plant.simulator(GetParam(), setup);
  sim->set_command(Vector3d::Constant(deg_to_rad(30)));
  const double w0 = robot.servo.no_load_speed_radps;
  double fastest = 0.0, arrived = -1.0;
  for (int i = 1; i <= 4000 && arrived < 0; ++i) {
    ASSERT_TRUE(sim->advance_to(i * 1e-4)) << sim->error();
    const SimSample s = sim->sample();
    fastest = std::max(fastest, s.servo_rate_radps.maxCoeff());
    if (s.config.servo_rad.minCoeff() >= deg_to_rad(29.99)) arrived = s.t_s;
  }
  ASSERT_GT(arrived, 0.0);
  EXPECT_GE(arrived, 0.1);
  EXPECT_LE(fastest, w0 * 1.01);
  EXPECT_GE(fastest, 0.9 * w0);
}

TEST_P(BothPlants, ALoadAboveStallBackDrivesTheServo) {
  // 12 g on the 0.612 kg payload needs 0.41 N m per servo at home against a 0.245 N m stall.
  // With its drive saturated the servo's torque is stall + b |w| (b = stall / w0, the
  // torque-speed line), so it is back-driven at |w| = (needed - stall) / b. The needed torque
  // is stationary where the crank passes horizontal (servo angle 0), so started at +3 deg at
  // that speed, commanded to +30 deg (its drive saturated from the start), the servo still
  // turns at it when it passes 0 deg. 1 % allows for the velocity terms and the small change of
  // the needed torque over 3 deg.
  const Plant& plant = reference_plant();
  const ServoSpec& servo = plant.robot().servo;
  StaticLoad load;
  load.gravity_B_mps2 = Vector3d(0, 0, -12 * units::kStandardGravity_mps2);
  load.payload = Payload::point(0.612);
  const StaticSolution at_home = plant.simbody().solve_static(plant.kinematics().forward(Vector3d::Zero()).config, load);
  const Vector3d predicted = -(at_home.servo_torque_Nm - Vector3d::Constant(servo.stall_torque_Nm)) /
                             servo.back_emf_damping_Nms_per_rad();
  ASSERT_LT(predicted.maxCoeff(), -1.0);  // the load is well above stall
  SimSetup setup;
  setup.payload = load.payload;
  setup.base = constant_g({0, 0, -12});
  setup.initial = plant.kinematics().forward(Vector3d::Constant(deg_to_rad(3.0))).config;
  setup.initial_command_rad = Vector3d::Constant(deg_to_rad(30.0));
  setup.initial_rate_radps = predicted;
  auto sim = plant.simulator(GetParam(), setup);
  SimSample prev = sim->sample(), s = prev;
  for (int i = 1; i <= 400 && s.config.servo_rad[0] > 0.0; ++i) {
    prev = s;
    ASSERT_TRUE(sim->advance_to(i * 2e-5)) << sim->error();
    s = sim->sample();
  }
  ASSERT_LE(s.config.servo_rad[0], 0.0);
  const double u = prev.config.servo_rad[0] / (prev.config.servo_rad[0] - s.config.servo_rad[0]);
  for (int i = 0; i < kNumLegs; ++i) {
    EXPECT_TRUE(s.saturated[i]);
    const double rate = prev.servo_rate_radps[i] + u * (s.servo_rate_radps[i] - prev.servo_rate_radps[i]);
    EXPECT_NEAR(rate, predicted[i], 0.01 * std::abs(predicted[i])) << "leg" << i + 1;
  }
}

TEST_P(BothPlants, TheGearTorqueIsTheOutputShaftsReactionAboutTheServoAxis) {
  // A 60 deg step of the reference robot with its SG-90 rotors, 1 g and the 0.612 kg payload:
  // the cranks accelerate hard, so the motor's torque and the gears' differ by J alpha. Two
  // independent answers for the torque the output shaft carries into the crank: the plant's
  // tau_motor - J alpha, and the servo joint's reaction moment about the servo axis (the crank
  // alone, without the rotor, in its equilibrium with the rod: reactions.h for the fast plant,
  // Simbody's mobilizer reaction for Simbody). Round-off and the plant's own accuracy: 1e-6 of
  // the motor's torque scale (stall). The split is real (checked): J alpha reaches a large
  // fraction of stall during the step.
  const Plant& plant = reference_plant();
  const ServoSpec& servo = plant.robot().servo;
  ASSERT_GT(servo.rotor_inertia_kgm2, 0.0);
  SimSetup setup;
  setup.payload = Payload::point(0.612);
  setup.base = constant_g({0, 0, -1});
  setup.initial = plant.kinematics().forward(Vector3d::Constant(deg_to_rad(-20))).config;
  setup.initial_command_rad = Vector3d::Constant(deg_to_rad(-20));
  auto sim = plant.simulator(GetParam(), setup);
  sim->set_command(Vector3d(deg_to_rad(20), deg_to_rad(10), deg_to_rad(-5)));
  double largest_split = 0.0;
  for (int i = 1; i <= 100; ++i) {
    ASSERT_TRUE(sim->advance_to(0.02 + i * 1e-3)) << sim->error();
    const SimSample s = sim->sample(true);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const JointReaction& j = s.joints[joint_id(leg, JointType::kServo)];
      const double shaft = j.axis_B.dot(j.moment_B_Nm);
      EXPECT_NEAR(s.gear_torque_Nm[leg], s.servo_torque_Nm[leg] - servo.rotor_inertia_kgm2 * s.servo_accel_radps2[leg], 1e-15);
      EXPECT_NEAR(shaft, s.gear_torque_Nm[leg], 1e-6 * servo.stall_torque_Nm) << "leg" << leg + 1 << " at " << s.t_s << " s";
      largest_split = std::max(largest_split, std::abs(s.gear_torque_Nm[leg] - s.servo_torque_Nm[leg]));
    }
  }
  EXPECT_GT(largest_split, 0.1 * servo.stall_torque_Nm);
}

INSTANTIATE_TEST_SUITE_P(Plants, BothPlants, ::testing::Values(PlantKind::kSimbody, PlantKind::kFast),
                         [](const auto& info) { return std::string(plant_name(info.param)); });

}  // namespace
}  // namespace stewie::dynamics
