// stewie's mechanics against MuJoCo, an independent simulator, through the MJCF export
// (dynamics/mjcf_export.h): the model MuJoCo compiles (bodies, masses, joints, constraints,
// actuators), the rigid statics solved from MuJoCo's own constraint Jacobian against stewie's
// quasi-static servo torques and ball forces, and a transient with stiff servos against both of
// stewie's plants. docs/mujoco.md has the numbers.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <filesystem>

#include "dynamics/linear_model.h"
#include "dynamics/reactions.h"
#include "geometry/units.h"
#include "tests/support/mujoco_support.h"
#include "tests/test_support.h"

namespace stewie::dynamics {
namespace {
using Eigen::Vector3d;
using testing::MujocoRobot;
using testing::reference_plant;
using testing::reference_robot;
using units::deg_to_rad;
using units::kStandardGravity_mps2;

std::string scratch_prefix() { return "stewie-mujoco-" + std::to_string(getpid()) + "-"; }
std::string scratch_dir(const std::string& what) {
  return (std::filesystem::path(::testing::TempDir()) / (scratch_prefix() + what)).string();
}
// The exports are scratch: removed when the binary's tests are done (MuJoCo holds its models in
// memory once loaded).
class RemoveScratch : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(::testing::TempDir(), ec))
      if (e.path().filename().string().rfind(scratch_prefix(), 0) == 0) std::filesystem::remove_all(e.path(), ec);
  }
};
[[maybe_unused]] const ::testing::Environment* const kRemoveScratch =
    ::testing::AddGlobalTestEnvironment(new RemoveScratch);

Payload offset_payload() {
  Payload p;
  p.mass_kg = 0.612;
  p.p_PQ_P = Vector3d(0.004, -0.003, 0.025);  // 25 mm above the plate point, a little off-centre
  p.I_Q_P = Vector3d(4e-4, 5e-4, 3e-4).asDiagonal();
  p.I_Q_P(0, 1) = p.I_Q_P(1, 0) = 2e-5;
  return p;
}

MjcfOptions with_payload(const Payload& p) {
  MjcfOptions o;
  o.payload = p;
  return o;
}

// ---- The compiled model ---------------------------------------------------------------------

TEST(MujocoCrossCheck, ExportLoadsWithStewiesBodiesJointsAndMasses) {
  const Robot& robot = reference_robot();
  const Payload payload = offset_payload();
  MujocoRobot mj(robot, with_payload(payload), scratch_dir("model"));
  const mjModel* m = mj.model();
  // world, base, 3 cranks, 3 rods, plate; 6 hinges + the plate's free joint; 3 connects; 3 servos.
  EXPECT_EQ(m->nbody, 9);
  EXPECT_EQ(m->njnt, 7);
  EXPECT_EQ(m->nq, 13);
  EXPECT_EQ(m->nv, 12);
  EXPECT_EQ(m->neq, 3);
  EXPECT_EQ(m->nu, 3);
  EXPECT_EQ(m->nmesh, 9);  // the reference robot's nine CAD products, each stored once

  // Masses are printed with 17 significant digits, so they come back to the last bit or two.
  const MovingMasses masses = MovingMasses::of(robot, payload);
  const double base_kg = geometry::body_mass_properties(robot.base).mass_kg;
  double total = 0.0;
  for (int b = 1; b < m->nbody; ++b) total += m->body_mass[b];
  EXPECT_NEAR(total, base_kg + moving_mass_kg(robot) + payload.mass_kg, 1e-14);
  EXPECT_NEAR(m->body_mass[mj_name2id(m, mjOBJ_BODY, "base")], base_kg, 1e-15);

  // Each moving body: mass, centre of mass in its frame, and central inertia. MuJoCo stores the
  // inertia diagonalised (principal moments, body_iquat), so the eigenvalues are compared:
  // a symmetric 3x3 eigen-solve in each code, round-off ~1e-16 of the largest moment.
  struct Check {
    const char* body;
    geometry::MassProperties mp;
  };
  const geometry::MassProperties crank = geometry::body_mass_properties(robot.crank);  // rotor as armature
  for (const Check& c : {Check{"leg1.crank", crank}, Check{"leg3.crank", crank}, Check{"leg2.rod", masses.rod},
                         Check{"plate", masses.plate_and_payload}}) {
    SCOPED_TRACE(c.body);
    const int b = mj_name2id(m, mjOBJ_BODY, c.body);
    ASSERT_GE(b, 0);
    EXPECT_NEAR(m->body_mass[b], c.mp.mass_kg, 1e-15 * c.mp.mass_kg + 1e-18);
    EXPECT_LT((Eigen::Map<const Eigen::Vector3d>(m->body_ipos + 3 * b) - c.mp.p_BoBcm_B).norm(), 1e-15);
    Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c.mp.I_Bcm_B).eigenvalues();
    Eigen::Vector3d mj_ev = Eigen::Map<const Eigen::Vector3d>(m->body_inertia + 3 * b);
    std::sort(mj_ev.data(), mj_ev.data() + 3);
    EXPECT_LT((mj_ev - ev).cwiseAbs().maxCoeff(), 1e-12 * ev.maxCoeff()) << mj_ev.transpose() << " vs " << ev.transpose();
  }
  // The servo: rotor inertia as armature, back-EMF as damping, its gain and its stall torque.
  const int servo = mj_name2id(m, mjOBJ_JOINT, "leg2.servo");
  const int dof = m->jnt_dofadr[servo];
  EXPECT_DOUBLE_EQ(m->dof_armature[dof], robot.servo.rotor_inertia_kgm2);
  EXPECT_DOUBLE_EQ(m->dof_damping[dof], robot.servo.back_emf_damping_Nms_per_rad());
  const int a = mj.actuator(1);
  EXPECT_DOUBLE_EQ(m->actuator_gainprm[a * mjNGAIN], robot.servo.position_gain_Nm_per_rad);
  EXPECT_DOUBLE_EQ(m->actuator_biasprm[a * mjNBIAS + 1], -robot.servo.position_gain_Nm_per_rad);
  EXPECT_DOUBLE_EQ(m->actuator_forcerange[2 * a + 1], robot.servo.stall_torque_Nm);
  EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * a], robot.servo.min_angle_rad);
}

TEST(MujocoCrossCheck, CadMeshesSitWhereStewiePlacesTheParts) {
  // Every mesh geom at home, as MuJoCo compiled it (it recentres each mesh on its own centroid
  // and moves the geom frame to match), against stewie's placed part: the bounding boxes of the
  // vertices in B agree to the STL's single precision (~1e-8 m at these sizes; 1e-7 m allowed).
  const Plant& plant = reference_plant();
  MujocoRobot mj(plant.robot(), {}, scratch_dir("meshes"));
  const mjModel* m = mj.model();
  mjData* d = mj.data();
  mj_resetData(m, d);
  mj_kinematics(m, d);
  const Configuration home = plant.kinematics().complete(Vector3d::Zero(), plant.kinematics().home());
  int checked = 0;
  for (const PlacedPart& pp : place_parts(plant.robot(), plant.kinematics().body_poses(home))) {
    const auto* shape = std::get_if<geometry::MeshShape>(&pp.part->shape);
    if (!shape) continue;
    SCOPED_TRACE(pp.name);
    const int g = mj_name2id(m, mjOBJ_GEOM, pp.name.c_str());
    ASSERT_GE(g, 0);
    ASSERT_EQ(m->geom_type[g], mjGEOM_MESH);
    const int mesh = m->geom_dataid[g];
    const Eigen::Map<const Vector3d> p(d->geom_xpos + 3 * g);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->geom_xmat + 9 * g);
    geometry::Box3 mj_box, stewie_box;
    for (int v = 0; v < m->mesh_vertnum[mesh]; ++v) {
      const float* q = m->mesh_vert + 3 * (m->mesh_vertadr[mesh] + v);
      const Vector3d w = p + R * Vector3d(q[0], q[1], q[2]);
      mj_box.min = mj_box.min.cwiseMin(w), mj_box.max = mj_box.max.cwiseMax(w);
    }
    for (const Vector3d& v : shape->mesh->vertices) {
      const Vector3d w = pp.X_BS * v;
      stewie_box.min = stewie_box.min.cwiseMin(w), stewie_box.max = stewie_box.max.cwiseMax(w);
    }
    EXPECT_LT((mj_box.min - stewie_box.min).cwiseAbs().maxCoeff(), 1e-7);
    EXPECT_LT((mj_box.max - stewie_box.max).cwiseAbs().maxCoeff(), 1e-7);
    ++checked;
  }
  EXPECT_EQ(checked, 5 + 1 + kNumLegs * (1 + 2));  // base 5 parts, plate 1, per leg crank 1 and rod 2
}

TEST(MujocoCrossCheck, ConnectsCloseAtStewiesConfigurations) {
  // The connects take their plate anchors from qpos0 (the home pose written), so at every
  // configuration stewie's kinematics closes, MuJoCo's constraint violation must vanish too:
  // it checks the written joint frames and anchors against stewie's geometry. Stewie closes its
  // loops to ~1e-15 m; 1e-12 m allows for the 17-digit round trip of every frame.
  const Plant& plant = reference_plant();
  MujocoRobot mj(plant.robot(), {}, scratch_dir("closure"));
  for (const auto& [roll, pitch, heave] : {std::array<double, 3>{0, 0, 0}, std::array<double, 3>{5, -3, 0.002},
                                           std::array<double, 3>{-6, 4, -0.003}}) {
    const KinematicsResult k = plant.kinematics().inverse(deg_to_rad(roll), deg_to_rad(pitch), heave);
    ASSERT_TRUE(k.ok) << k.error;
    mj.set_configuration(k.config);
    const testing::MujocoStatics s = mj.solve_rigid_statics(Vector3d(0, 0, -kStandardGravity_mps2), Vector3d::Zero());
    EXPECT_LT(s.connect_error_m, 1e-12) << roll << " " << pitch << " " << heave;
    EXPECT_EQ(s.equality_rows, 9);
  }
}

// ---- The command ---------------------------------------------------------------------------

struct CommandResult {
  int exit_code = -1;
  std::string output;  ///< standard output and error together
};
CommandResult run_stewie_command(const std::string& args) {
  CommandResult r;
  FILE* p = popen((std::string(STEWIE_BINARY) + " " + args + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof(buf), p)) r.output += buf;
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(MujocoCrossCheck, ExportCommandWritesAModelMujocoLoadsAndNamesTheFileOnError) {
  const std::string dir = scratch_dir("cli");
  std::filesystem::create_directories(dir);
  const std::string xml = dir + "/stewie.xml";
  const CommandResult ok = run_stewie_command("export-mjcf --out " + xml);
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("wrote " + xml), std::string::npos) << ok.output;
  EXPECT_FALSE(std::filesystem::exists(xml + ".tmp"));
  char error[1000] = "";
  mjModel* m = mj_loadXML(xml.c_str(), nullptr, error, sizeof(error));
  ASSERT_NE(m, nullptr) << error;
  EXPECT_EQ(m->nmesh, 9);
  mj_deleteModel(m);

  // A file that cannot be written: exit 2, the message names it, nothing is left behind.
  const std::string bad = dir + "/no-such-dir/robot.xml";
  const CommandResult err =
      run_stewie_command("export-mjcf --robot " + studies::reference_solids_robot_path() + " --out " + bad);
  EXPECT_EQ(err.exit_code, 2) << err.output;
  EXPECT_NE(err.output.find(bad), std::string::npos) << err.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/no-such-dir"));
  // The same with meshes to write: the mesh folder is not created either.
  const CommandResult err_meshes = run_stewie_command("export-mjcf --out " + bad);
  EXPECT_EQ(err_meshes.exit_code, 2) << err_meshes.output;
  EXPECT_NE(err_meshes.output.find(bad), std::string::npos) << err_meshes.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/no-such-dir"));
  // A bad command line: exit 2.
  EXPECT_EQ(run_stewie_command("export-mjcf --outt x.xml").exit_code, 2);
}

// ---- Rigid statics ------------------------------------------------------------------------

struct StaticCase {
  std::string name;
  Vector3d gravity_g;  ///< apparent gravity, in g
  Payload payload;
  Vector3d plate_force_N = Vector3d::Zero();
  double roll_deg = 0, pitch_deg = 0, heave_m = 0;
};

std::vector<StaticCase> static_cases() {
  return {
      {"pad-1g", Vector3d(0, 0, -1), Payload::point(0.612)},
      {"boost-6g", Vector3d(0, 0, -6), Payload::point(0.612)},
      {"lateral-3g", Vector3d(0, 3, -1), offset_payload()},
      {"tilted-heaved-12g", Vector3d(0.5, -1, -12), Payload::point(0.612), Vector3d(1, -2, 3), 5, -3, 0.002},
      {"tilted-lowered-lateral", Vector3d(-2, 1.5, -4), offset_payload(), Vector3d(-0.5, 0.5, -1), -6, 4, -0.003},
  };
}

// Largest servo-torque and ball-force difference between MuJoCo's statics and stewie's
// (Simbody's solve_static), relative to the largest stewie torque / ball force of the case.
struct StaticDifference {
  double torque = 0.0, ball = 0.0;
  Vector3d mujoco_torque_Nm, stewie_torque_Nm;
};
StaticDifference compare_statics(MujocoRobot& mj, const Plant& plant, const StaticCase& c) {
  const KinematicsResult k = plant.kinematics().inverse(deg_to_rad(c.roll_deg), deg_to_rad(c.pitch_deg), c.heave_m);
  EXPECT_TRUE(k.ok) << k.error;
  StaticLoad load;
  load.gravity_B_mps2 = c.gravity_g * kStandardGravity_mps2;
  load.plate_force_B_N = c.plate_force_N;
  load.payload = c.payload;
  const StaticSolution ref = plant.simbody().solve_static(k.config, load);
  mj.set_configuration(k.config);
  const testing::MujocoStatics s = mj.solve_rigid_statics(load.gravity_B_mps2, load.plate_force_B_N);
  EXPECT_LT(s.residual, 1e-12) << c.name;  // a square, well-conditioned 12 x 12 solve
  StaticDifference d;
  d.mujoco_torque_Nm = s.servo_torque_Nm;
  d.stewie_torque_Nm = ref.servo_torque_Nm;
  d.torque = (s.servo_torque_Nm - ref.servo_torque_Nm).cwiseAbs().maxCoeff() / ref.servo_torque_Nm.cwiseAbs().maxCoeff();
  double ball_scale = 0.0, ball_diff = 0.0;
  for (int i = 0; i < kNumLegs; ++i) {
    // stewie's ball reaction is the rod's force on the plate; MuJoCo's multiplier is the force
    // on the rod (body1): equal and opposite.
    const Vector3d stewie_ball = ref.joints[joint_id(i, JointType::kBall)].force_B_N;
    ball_scale = std::max(ball_scale, stewie_ball.norm());
    ball_diff = std::max(ball_diff, (s.ball_force_on_rod_B_N[i] + stewie_ball).norm());
  }
  d.ball = ball_diff / ball_scale;
  return d;
}

TEST(MujocoCrossCheck, RigidStaticsServoTorquesMatchStewie) {
  // Two independent statics of the same rigid mechanism: MuJoCo's generalized gravity and its
  // connect Jacobian (12 x 12 solve), and Simbody's locked-servo constrained solve (the path of a
  // quasi_static case). Same masses, centres of mass and joint frames to 17 digits, so they can
  // only differ by round-off: ~1e-15 x the 12 x 12 system's condition number (about 1e3 here).
  // 1e-9 of the case's largest torque is the project's golden tolerance; a 1e-6 error in any
  // mass or a sign error in any term is orders of magnitude above it (NegativeControls).
  const Plant& plant = reference_plant();
  const auto cases = static_cases();
  std::map<std::string, std::unique_ptr<MujocoRobot>> by_payload;  // one export per payload
  for (const StaticCase& c : cases) {
    const std::string key = c.payload.mass_kg == 0.612 && c.payload.p_PQ_P.isZero() ? "point" : "offset";
    auto& mj = by_payload[key];
    if (!mj) mj = std::make_unique<MujocoRobot>(plant.robot(), with_payload(c.payload), scratch_dir("statics-" + key));
    const StaticDifference d = compare_statics(*mj, plant, c);
    std::printf("  %-24s torques MuJoCo [% .9f % .9f % .9f] stewie [% .9f % .9f % .9f] N m; worst rel diff "
                "torque %.2e ball %.2e\n",
                c.name.c_str(), d.mujoco_torque_Nm[0], d.mujoco_torque_Nm[1], d.mujoco_torque_Nm[2], d.stewie_torque_Nm[0],
                d.stewie_torque_Nm[1], d.stewie_torque_Nm[2], d.torque, d.ball);
    EXPECT_LT(d.torque, 1e-9) << c.name;
    EXPECT_LT(d.ball, 1e-9) << c.name;
  }
}

TEST(MujocoCrossCheck, RigidStaticsAlsoMatchTheFastReactionKernel) {
  // The same against stewie's Eigen kernel (reactions.h), which the envelope and the transient
  // reports use. Same reasoning and tolerance as above.
  const Plant& plant = reference_plant();
  const StaticCase c = static_cases()[3];
  MujocoRobot mj(plant.robot(), with_payload(c.payload), scratch_dir("kernel"));
  const KinematicsResult k = plant.kinematics().inverse(deg_to_rad(c.roll_deg), deg_to_rad(c.pitch_deg), c.heave_m);
  ASSERT_TRUE(k.ok);
  const Vector3d g = c.gravity_g * kStandardGravity_mps2;
  const ReactionSolution fast =
      solve_reactions(JointGeometry::of(plant.kinematics(), k.config),
                      static_loads(MovingMasses::of(plant.robot(), c.payload), plant.kinematics().body_poses(k.config), g,
                                   c.plate_force_N));
  mj.set_configuration(k.config);
  const testing::MujocoStatics s = mj.solve_rigid_statics(g, c.plate_force_N);
  EXPECT_LT((s.servo_torque_Nm - fast.servo_torque_Nm).cwiseAbs().maxCoeff(),
            1e-9 * fast.servo_torque_Nm.cwiseAbs().maxCoeff());
}

TEST(MujocoCrossCheck, PrimitiveSolidsRobotExportsAndMatches) {
  // A robot without CAD (STEWIE as simple solids, studies/robots/stewie-solids.yaml): primitive
  // geoms, no meshes, and the same statics to the same tolerance as above.
  const Robot robot = studies::load_robot(studies::reference_solids_robot_path());
  const Plant plant(robot);
  const StaticCase c = static_cases()[3];
  MujocoRobot mj(robot, with_payload(c.payload), scratch_dir("solids"));
  EXPECT_EQ(mj.model()->nmesh, 0);
  EXPECT_EQ(mj.model()->nbody, 9);
  const StaticDifference d = compare_statics(mj, plant, c);
  std::printf("  solids robot, %s: worst rel diff torque %.2e ball %.2e\n", c.name.c_str(), d.torque, d.ball);
  EXPECT_LT(d.torque, 1e-9);
  EXPECT_LT(d.ball, 1e-9);
}

TEST(MujocoCrossCheck, NegativeControlsMakeTheStaticsCheckFail) {
  // The comparison can fail: a plate 1 % heavier, or one servo's actuator turned round (a sign
  // flipped in the export), puts the difference far above the 1e-9 tolerance.
  const Plant& plant = reference_plant();
  const StaticCase c = static_cases()[1];  // boost-6g
  MujocoRobot mj(plant.robot(), with_payload(c.payload), scratch_dir("negative"));
  EXPECT_LT(compare_statics(mj, plant, c).torque, 1e-9);
  const int plate = mj.plate_body();
  mj.model()->body_mass[plate] *= 1.01;
  const double heavier = compare_statics(mj, plant, c).torque;
  EXPECT_GT(heavier, 1e-3) << "a 1 % heavier plate (with payload) went unnoticed";
  mj.model()->body_mass[plate] /= 1.01;
  mj.model()->actuator_gear[6 * mj.actuator(0)] = -1.0;
  const double flipped = compare_statics(mj, plant, c).torque;
  EXPECT_GT(flipped, 1.0) << "a reversed servo went unnoticed";  // its torque changes sign: 2 x |tau|
  std::printf("  negative controls: plate +1 %% -> %.2e, leg1 actuator reversed -> %.2e (tolerance 1e-9)\n", heavier,
              flipped);
}

// ---- A transient with stiff servos --------------------------------------------------------

struct Trace {
  std::vector<double> heave_m;      ///< plate point z from home, every 1 ms
  std::vector<Vector3d> servo_rad;  ///< every 1 ms
  double connect_error_m = 0.0;     ///< MuJoCo: the largest violation of a connect over the run
};

// STEWIE with stiff servos and only what MuJoCo's actuator can say: 10 x the position gain
// (28 N m/rad: a 6 g boost with the payload deflects a servo by a few mrad), no dead band, no
// backlash, no friction.
Robot stiff_servo_robot() {
  ServoSpec s = reference_robot().servo;
  s.position_gain_Nm_per_rad *= 10.0;
  s.deadband_us = 0.0;
  s.backlash_rad = 0.0;
  s.friction_Nm = 0.0;
  return RobotBuilder(reference_robot()).servo(s).build();
}

struct TransientCase {
  std::string name;
  Vector3d f_B_mps2;  ///< specific force of the base (constant from t = 0: a step load)
  Payload payload;
  double step_at_s = -1;  ///< a servo command step, on a 20 ms frame boundary (-1: none)
  double step_roll_deg = 0, step_heave_m = 0;
};

Trace run_stewie(const Plant& plant, PlantKind kind, const TransientCase& c, double duration_s) {
  SimSetup setup;
  setup.payload = c.payload;
  setup.base = std::make_shared<const BaseMotion>(BaseMotion::constant(c.f_B_mps2));
  setup.initial = plant.kinematics().inverse(0, 0, 0).config;
  setup.initial_command_rad = setup.initial.servo_rad;
  auto sim = plant.simulator(kind, setup);
  const double z0 = plant.kinematics().home().p_BP_B.z();
  Trace t;
  const int n = static_cast<int>(std::lround(duration_s * 1000));
  for (int i = 1; i <= n; ++i) {
    // A command given in the frame before the step is latched at the frame boundary.
    if (c.step_at_s > 0 && i == static_cast<int>(std::lround(c.step_at_s * 1000)) - 10)
      sim->set_command(plant.kinematics().inverse(deg_to_rad(c.step_roll_deg), 0, c.step_heave_m).config.servo_rad);
    EXPECT_TRUE(sim->advance_to(i * 1e-3)) << sim->error();
    const SimSample s = sim->sample(false);
    t.heave_m.push_back(s.config.plate.p_BP_B.z() - z0);
    t.servo_rad.push_back(s.config.servo_rad);
  }
  return t;
}

Trace run_mujoco(MujocoRobot& mj, const Plant& plant, const TransientCase& c, double duration_s, double dt_s,
                 int integrator = mjINT_RK4) {
  mjModel* m = mj.model();
  mjData* d = mj.data();
  m->opt.timestep = dt_s;
  m->opt.integrator = integrator;
  for (int k = 0; k < 3; ++k) m->opt.gravity[k] = -c.f_B_mps2[k];
  mj.set_configuration(plant.kinematics().inverse(0, 0, 0).config);
  const Vector3d step = plant.kinematics().inverse(deg_to_rad(c.step_roll_deg), 0, c.step_heave_m).config.servo_rad;
  const double z0 = plant.kinematics().home().p_BP_B.z();
  Trace t;
  const int per_ms = static_cast<int>(std::lround(1e-3 / dt_s));
  const int n = static_cast<int>(std::lround(duration_s * 1000));
  for (int i = 1; i <= n; ++i) {
    for (int k = 0; k < per_ms; ++k) {
      const bool stepped = c.step_at_s > 0 && d->time >= c.step_at_s - 0.5 * dt_s;
      for (int leg = 0; leg < kNumLegs; ++leg) d->ctrl[mj.actuator(leg)] = stepped ? step[leg] : 0.0;
      mj_step(m, d);
      for (int r = 0; r < d->nefc; ++r)
        if (d->efc_type[r] == mjCNSTR_EQUALITY) t.connect_error_m = std::max(t.connect_error_m, std::abs(d->efc_pos[r]));
    }
    t.heave_m.push_back(mj.plate_pose().p_BP_B.z() - z0);
    t.servo_rad.push_back(mj.servo_rad());
  }
  return t;
}

struct TraceDifference {
  double heave_m = 0, servo_rad = 0, heave_range_m = 0, servo_range_rad = 0;
};
TraceDifference difference(const Trace& a, const Trace& b) {
  TraceDifference d;
  double hmin = 1e9, hmax = -1e9, smin = 1e9, smax = -1e9;
  for (std::size_t i = 0; i < a.heave_m.size(); ++i) {
    d.heave_m = std::max(d.heave_m, std::abs(a.heave_m[i] - b.heave_m[i]));
    d.servo_rad = std::max(d.servo_rad, (a.servo_rad[i] - b.servo_rad[i]).cwiseAbs().maxCoeff());
    hmin = std::min(hmin, b.heave_m[i]), hmax = std::max(hmax, b.heave_m[i]);
    smin = std::min(smin, b.servo_rad[i].minCoeff()), smax = std::max(smax, b.servo_rad[i].maxCoeff());
  }
  d.heave_range_m = hmax - hmin;
  d.servo_range_rad = smax - smin;
  return d;
}

TEST(MujocoCrossCheck, StiffServoTransientMatchesBothPlants) {
  // 0.2 s from rest at home: the load steps on at t = 0 (the plate drops into its servos and
  // rings on its servo loops), and in the second case a command step at 0.1 s.
  // MuJoCo: RK4 at 0.1 ms, the connects at its stiffest safe setting (time constant 2 steps =
  // 0.2 ms, impedance 0.9999). Three things separate the answers:
  //   - stewie's two plants from each other: their integrator tolerances (relative 1e-7,
  //     1e-9 rad absolute), measured 1.7e-7 rad and 1.6e-9 m apart here;
  //   - MuJoCo's soft connects: the balls give way by the printed connect error (4e-10 m at
  //     1 g, 4e-9 m at 6 g), which moves the plate by about as much;
  //   - RK4's error at 0.1 ms: the fastest mode (~120 Hz) has 80 steps a period.
  // Measured MuJoCo against either plant: 3.7e-9 m of heave and 5.1e-7 rad of servo angle. The
  // tolerances, 2e-8 m and 2e-6 rad, are four to five times that and under 1e-3 of the motion's
  // own range (checked below), so a wrong mass (a 1 % heavier plate moves the 1 g sag by
  // 3e-7 m: the negative control at the end), a wrong gain or a flipped sign fails.
  constexpr double kHeaveTol_m = 2e-8, kServoTol_rad = 2e-6;
  const Robot robot = stiff_servo_robot();
  const Plant plant(robot);
  MjcfOptions o;
  o.payload = Payload::point(0.612);
  o.timestep_s = 1e-4;
  o.connect_timeconst_s = 2e-4;
  MujocoRobot mj(robot, o, scratch_dir("transient"));
  const double g0 = kStandardGravity_mps2;
  for (const TransientCase& c :
       {TransientCase{"pad-drop-1g", Vector3d(0, 0, g0), Payload::point(0.612)},
        TransientCase{"boost-6g-lateral-and-step", Vector3d(1.5 * g0, -g0, 6 * g0), Payload::point(0.612), 0.1, 3.0, 0.002}}) {
    SCOPED_TRACE(c.name);
    const double duration = 0.2;
    const Trace fast = run_stewie(plant, PlantKind::kFast, c, duration);
    const Trace simbody = run_stewie(plant, PlantKind::kSimbody, c, duration);
    const Trace mujoco = run_mujoco(mj, plant, c, duration, 1e-4);
    const TraceDifference mf = difference(mujoco, fast), ms = difference(mujoco, simbody), fs = difference(fast, simbody);
    std::printf("  %-28s heave range %.4f mm, servo range %.4f rad; MuJoCo-fast: heave %.2e m, servo %.2e rad; "
                "MuJoCo-Simbody: heave %.2e m, servo %.2e rad; fast-Simbody: heave %.2e m, servo %.2e rad; "
                "MuJoCo connect error %.2e m\n",
                c.name.c_str(), units::m_to_mm(mf.heave_range_m), mf.servo_range_rad, mf.heave_m, mf.servo_rad, ms.heave_m,
                ms.servo_rad, fs.heave_m, fs.servo_rad, mujoco.connect_error_m);
    EXPECT_LT(mf.heave_m, kHeaveTol_m);
    EXPECT_LT(mf.servo_rad, kServoTol_rad);
    EXPECT_LT(ms.heave_m, kHeaveTol_m);
    EXPECT_LT(ms.servo_rad, kServoTol_rad);
    // The tolerances are small against the motion itself.
    EXPECT_GT(mf.heave_range_m, 1e3 * kHeaveTol_m);
    EXPECT_GT(mf.servo_range_rad, 5e2 * kServoTol_rad);
    // For the record (docs/mujoco.md): MuJoCo's default Euler at 1 ms and at 0.2 ms, the steps
    // the benchmarks time. Not asserted: an accuracy/speed trade, not a check.
    for (const double dt : {1e-3, 2e-4}) {
      const TraceDifference e = difference(run_mujoco(mj, plant, c, duration, dt, mjINT_EULER), fast);
      std::printf("    MuJoCo Euler at %.1f ms against the fast plant: heave %.2e m, servo %.2e rad\n", units::s_to_ms(dt), e.heave_m,
                  e.servo_rad);
    }
  }
  // Negative control: the same check with a 1 % heavier plate (and payload) in MuJoCo fails.
  const TransientCase pad{"pad-drop-1g", Vector3d(0, 0, g0), Payload::point(0.612)};
  mj.model()->body_mass[mj.plate_body()] *= 1.01;
  const TraceDifference heavier = difference(run_mujoco(mj, plant, pad, 0.2, 1e-4), run_stewie(plant, PlantKind::kFast, pad, 0.2));
  std::printf("  negative control: plate +1 %% -> heave %.2e m, servo %.2e rad\n", heavier.heave_m, heavier.servo_rad);
  EXPECT_GT(heavier.heave_m, 3 * kHeaveTol_m) << "a 1 % heavier plate went unnoticed";
}

// ---- Modes ----------------------------------------------------------------------------------

// MuJoCo's undamped servo modes of the rigid mechanism at rest at home with no gravity (no
// preload, so no geometric stiffness): its joint-space mass matrix (mj_fullM, with the hinge's
// armature) and its actuators' stiffness -biasprm[1] moment moment', both on the null space of
// the connects' Jacobian, then K phi = w^2 M phi. Sorted, Hz.
Eigen::VectorXd mujoco_servo_modes_Hz(MujocoRobot& mj, const Plant& plant) {
  mjModel* m = mj.model();
  mjData* d = mj.data();
  const int nv = m->nv;
  m->opt.jacobian = mjJAC_DENSE;
  mju_zero3(m->opt.gravity);
  mj.set_configuration(plant.kinematics().complete(Vector3d::Zero(), plant.kinematics().home()));
  mj_forward(m, d);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> M(nv, nv);
  mj_fullM(m, M.data(), d->qM);
  Eigen::MatrixXd J(0, nv), K = Eigen::MatrixXd::Zero(nv, nv);
  for (int r = 0; r < d->nefc; ++r) {
    if (d->efc_type[r] != mjCNSTR_EQUALITY) continue;
    J.conservativeResize(J.rows() + 1, nv);
    J.row(J.rows() - 1) = Eigen::Map<const Eigen::RowVectorXd>(d->efc_J + r * nv, nv);
  }
  for (int a = 0; a < m->nu; ++a) {
    const Eigen::Map<const Eigen::VectorXd> moment(d->actuator_moment + a * nv, nv);
    K += -m->actuator_biasprm[a * mjNBIAS + 1] * moment * moment.transpose();
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
  svd.setThreshold(1e-9);
  const Eigen::MatrixXd N = svd.matrixV().rightCols(nv - svd.rank());
  const Eigen::MatrixXd Mr = N.transpose() * M * N, Kr = N.transpose() * K * N;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (Kr + Kr.transpose()), 0.5 * (Mr + Mr.transpose()));
  Eigen::VectorXd f = es.eigenvalues().cwiseMax(0.0).cwiseSqrt() / units::kTwoPi;
  std::sort(f.data(), f.data() + f.size());
  return f;
}

// stewie's: the linear model of the same rigid robot (Simbody's mass matrix with the rotors as
// flywheels coupled to the servo angles, the servo stiffness by differences of the servo law).
Eigen::VectorXd stewie_servo_modes_Hz(const Plant& plant, const Payload& payload) {
  const LinearModel lm = linearize(plant, Vector3d::Zero(), Vector3d::Zero(), payload);
  EXPECT_TRUE(lm.ok) << lm.error;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(lm.K, lm.M);
  Eigen::VectorXd f = es.eigenvalues().cwiseMax(0.0).cwiseSqrt() / units::kTwoPi;
  std::sort(f.data(), f.data() + f.size());
  return f;
}

TEST(MujocoCrossCheck, RigidServoModesMatchWithTheRotorAsArmatureOnly) {
  // The servo modes of the rigid reference robot (structure off: MuJoCo's export is rigid) with
  // a 0.612 kg payload, from MuJoCo's mass matrix (the rotor as the hinge's armature, which acts
  // about the servo axis alone) and from stewie's linear model. Independent mass matrices and
  // stiffnesses: they agree to round-off and the differencing error of stewie's K (central
  // differences at 1e-7: ~1e-9 relative), so 1e-6 of each frequency. The rotor is most of the
  // servo-coordinate inertia (1.2e-4 kg m^2 against the crank's ~1e-6 and the reflected plate's),
  // so leaving it out, or counting it twice, moves the modes by far more (checked below).
  Structure rigid;
  const Robot robot = RobotBuilder(reference_robot()).structure(rigid).build();
  const Plant plant(robot);
  const Payload payload = Payload::point(0.612);
  MujocoRobot mj(robot, with_payload(payload), scratch_dir("modes"));
  const Eigen::VectorXd f_mj = mujoco_servo_modes_Hz(mj, plant), f_st = stewie_servo_modes_Hz(plant, payload);
  ASSERT_EQ(f_mj.size(), 3);
  ASSERT_EQ(f_st.size(), 3);
  std::printf("  servo modes: MuJoCo [%.6f %.6f %.6f] Hz, stewie [%.6f %.6f %.6f] Hz\n", f_mj[0], f_mj[1], f_mj[2], f_st[0],
              f_st[1], f_st[2]);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(f_st[k], f_mj[k], 1e-6 * f_mj[k]) << "mode " << k;
  // Negative controls: MuJoCo without the armature, and with twice it, differ by percents.
  const double J = robot.servo.rotor_inertia_kgm2;
  ASSERT_GT(J, 0.0);
  for (const double factor : {0.0, 2.0}) {
    for (int i = 0; i < kNumLegs; ++i) mj.model()->dof_armature[mj.servo_dof(i)] = factor * J;
    const Eigen::VectorXd f = mujoco_servo_modes_Hz(mj, plant);
    std::printf("  negative control: armature x %.0f -> [%.4f %.4f %.4f] Hz\n", factor, f[0], f[1], f[2]);
    EXPECT_GT((f - f_st).cwiseAbs().maxCoeff(), 1e-2 * f_st.minCoeff()) << "armature x " << factor << " went unnoticed";
  }
}

}  // namespace
}  // namespace stewie::dynamics
