// The top plate reduced by Craig-Bampton and coupled into the vibration cases' linear model at
// its three ball joints (docs/fe.md, "A flexible plate in the mechanism's modes"). C3D10 at
// 5 mm here (one to two elements through the 4 mm plate, the seats refined to 1.7 mm): the
// checks compare the reduction with CalculiX and the coupled model with its limits, each at
// the same mesh, so they do not need the 3.5 mm of the robot file's default; 5 mm keeps the
// two reductions (E as it is, and E x 1e4) to a few seconds.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <fmt/format.h>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <unistd.h>

#include "geometry/units.h"
#include "loads/vibration/flexible_plate.h"
#include "loads/vibration/vibration.h"
#include "studies/input/config.h"
#include "tests/test_support.h"

namespace stewie {
namespace {

using Eigen::MatrixXd;
using testing::reference_plant;
using testing::reference_robot;

constexpr double kMeshSize_m = 5e-3;
constexpr int kModes = 8;

const loads::PlateDeformation& plate(double youngs_scale = 1.0) {
  auto make = [](double scale) {
    loads::PlateReductionOptions o;
    o.mesh_size_m = kMeshSize_m;
    o.modes = kModes;
    o.youngs_scale = scale;
    return loads::reduce_plate(reference_robot(), o);
  };
  static const loads::PlateDeformation nominal = make(1.0);
  static const loads::PlateDeformation stiff = make(1e4);
  return youngs_scale == 1.0 ? nominal : stiff;
}

// The modes-pad case's equilibrium: 1 g down, the paper's 0.612 kg on the plate, home.
loads::VibrationBase pad(double payload_kg = 0.612) {
  loads::VibrationBase b;
  b.payload = dynamics::Payload::point(payload_kg);
  return b;
}

// The share of a mode's strain energy in the plate's own deformation (its last p coordinates,
// their own stiffness): near 1 for a plate mode, near 0 for the mechanism's.
double plate_share(const dynamics::LinearModel& m, const Eigen::VectorXd& phi, const loads::PlateDeformation& plate) {
  const Eigen::VectorXd e = phi.tail(plate.p);
  return e.dot(plate.K * e) / phi.dot(m.K * phi);
}

// The reduced model held at its balls has CalculiX's frequencies for the same hold: stewie's
// stiffness and mass (c3d10.cpp) on CalculiX's shapes give CalculiX's eigenvalues. 3e-5
// (measured: 1.7e-5 below for the eighth, less for the others; what is left is the two codes'
// element integration on curved elements and CalculiX's printed digits). The mesh's mass is the declared.
TEST(FeCraigBampton, HeldAtItsBallsItHasCalculixsFrequencies) {
  const loads::PlateDeformation& p = plate();
  ASSERT_EQ(p.cb.modes, kModes);
  for (int k = 0; k < kModes; ++k) {
    EXPECT_NEAR(p.cb.fixed_interface_Hz[k], p.cb.calculix_fixed_interface_Hz[k], 3e-5 * p.cb.calculix_fixed_interface_Hz[k])
        << "mode " << k + 1;
  }
  fmt::print("plate held at its balls ({} nodes): first modes {:.1f}, {:.1f}, {:.1f} Hz (CalculiX {:.1f}, {:.1f}, {:.1f})\n",
             p.part.mesh.nodes_S_m.size(), p.cb.fixed_interface_Hz[0], p.cb.fixed_interface_Hz[1], p.cb.fixed_interface_Hz[2],
             p.cb.calculix_fixed_interface_Hz[0], p.cb.calculix_fixed_interface_Hz[1], p.cb.calculix_fixed_interface_Hz[2]);
  double mass = 0;
  for (int i = 0; i < p.cb.full.M.rows(); i += 3)
    for (int j = 0; j < p.cb.full.M.cols(); j += 3) mass += p.cb.full.M.coeff(i, j);
  EXPECT_NEAR(mass, p.part.material.mass_kg, 1e-12);
  EXPECT_NEAR(mass, 0.053, 1e-12);
}

// The constraint modes hold the six rigid motions exactly (a rigid motion of the balls is
// strain-free), so what is left after the projection is three strain shapes and the modes:
// independent (M positive definite, well conditioned), free of rigid content (1e-12: round-off
// of the projection), and its strain energy positive.
TEST(FeCraigBampton, DeformationShapesAreFreeOfRigidMotionAndIndependent) {
  const loads::PlateDeformation& p = plate();
  EXPECT_EQ(p.p, 3 + kModes);
  EXPECT_LT(p.rigid_residual, 1e-12);
  const Eigen::SelfAdjointEigenSolver<MatrixXd> m(p.M), k(p.K);
  EXPECT_GT(m.eigenvalues().minCoeff(), 1e-6 * m.eigenvalues().maxCoeff());
  EXPECT_GT(k.eigenvalues().minCoeff(), 0.0);
  // The CB reduced stiffness has the six rigid motions in its null space.
  const Eigen::SelfAdjointEigenSolver<MatrixXd> cbk(p.cb.K.topLeftCorner(9, 9));
  EXPECT_LT(cbk.eigenvalues()[5], 1e-9 * cbk.eigenvalues()[8]);
  EXPECT_GT(cbk.eigenvalues()[6], 1e-3 * cbk.eigenvalues()[8]);
}

// The coupled model of modes-pad: M positive definite; the total mass (every mode's effective
// mass summed) is the rigid model's, to 1e-9 (round-off of two eigen solves): the deformation
// carries no momentum of its own and the payload's share comes back through Gamma's new rows.
// The ball bushings' stiffness as the coupling assumes it (K_b along and across the rod)
// reproduces the rigid model's ball forces (Simbody's), and the accelerometer's rigid map is
// -P M^-1 K as the coupling's replacement of its dynamics takes it.
TEST(FeCraigBampton, CoupledModelKeepsTheMassAndTheRigidModelsMaps) {
  const dynamics::LinearModel rigid = loads::linearize_case(reference_plant(), pad());
  ASSERT_TRUE(rigid.ok) << rigid.error;
  const dynamics::LinearModel flex = loads::with_flexible_plate(rigid, reference_robot(), pad().payload, plate());
  ASSERT_EQ(flex.n, rigid.n + plate().p);
  const Eigen::SelfAdjointEigenSolver<MatrixXd> mass(flex.M);
  EXPECT_GT(mass.eigenvalues().minCoeff(), 0.0);
  const auto rm = loads::solve_modes(rigid), fm = loads::solve_modes(flex);
  for (int k = 0; k < 6; ++k) {
    double r = 0, f = 0;
    for (const auto& m : rm) r += m.effective_mass[k];
    for (const auto& m : fm) f += m.effective_mass[k];
    EXPECT_NEAR(f, r, 1e-9 * r) << "direction " << k;
    if (k == 2) fmt::print("total effective mass z: rigid {:.6f} kg, flexible {:.6f} kg\n", r, f);
  }
  // The ball forces: Simbody's map is -K_b L (its bushing), to 1e-4 (the preload's
  // geometric terms, F0 / (k L_rod), are about 1e-5).
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    const loads::BallBushing b = loads::ball_bushing(rigid, reference_robot(), i);
    const MatrixXd simbody = rigid.Yx.middleRows(dynamics::linear_output::kJointForce + 3 * (3 * i + 2), 3);
    EXPECT_LT((simbody + b.K_B * b.L).norm(), 1e-4 * simbody.norm()) << "leg " << i + 1;
  }
  // Accelerometer rows: Yx = -P M^-1 K (the plate origin's map P), Yv = -P M^-1 C.
  const dynamics::BodyMotion& pm = rigid.bodies.front();
  ASSERT_EQ(pm.name, "plate");
  const MatrixXd PK = -pm.map.bottomRows(3) * rigid.M.ldlt().solve(rigid.K);
  const MatrixXd acc = rigid.Yx.middleRows(dynamics::linear_output::kPlateAccel, 3);
  EXPECT_LT((acc - PK).norm(), 1e-5 * PK.norm());
  // Gear torque rows: the servo's less J times its acceleration, J s' M^-1 K from the servo's,
  // with s the crank's rotation about the servo axis. 2e-3: the servo angle is the crank
  // bushing's first coordinate, which the axis projection of the crank's rotation matches only
  // to the crank's tilt under its preload (measured 5.8e-4).
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    const auto& crank = rigid.bodies[1 + 2 * i];
    const Eigen::RowVectorXd s = reference_robot().legs[i].axis_B.transpose() * crank.map.topRows(3);
    const Eigen::RowVectorXd inertial = reference_robot().servo.rotor_inertia_kgm2 * s * rigid.M.ldlt().solve(rigid.K);
    const Eigen::RowVectorXd simbody =
        rigid.Yx.row(dynamics::linear_output::kGearTorque + i) - rigid.Yx.row(dynamics::linear_output::kServoTorque + i);
    EXPECT_LT((simbody - inertial).norm(), 2e-3 * inertial.norm()) << "leg " << i + 1;
  }
}

// Test (a): as the servos, the links and the joints stiffen (x 1 .. 1e6) the ball centres come
// to rest, the mechanism's own modes rise past the plate's, and the coupled model's lowest
// mode, the plate's, approaches the plate held at its balls from below (a softer support only
// lowers it). The elbows are pins: stiffening what the robot has leaves each rod free to swing
// about its elbow, and the plate's bending swings them (the limit is then a plate held in two
// directions a ball, 213 Hz at this mesh, printed); so the elbow pins are locked too, by a
// spring on each elbow's angle of the elbow bolt's tilt stiffness (50 N m/rad) times s. No
// payload and no gravity: the held plate is the bare plate, and with no preload the linear
// model of a robot whose every stiffness is s times larger is the same model with K times s
// (checked through Simbody at s = 100, to 1e-6). Stiffening the model rather than the robot
// keeps Simbody's equilibrium out of it: its 1e-9 N residual is below the round-off of springs
// 1e3 times stiffer. The steps end at 1e5: beyond it the finite-difference noise of the stiff
// members' K (1e-9 of it, times s) outweighs the plate's own stiffness. The last step is within
// 0.5 %, the error falls as 1/s (the supports' compliance), and its extrapolation (Richardson,
// first order) to rigid supports is the held plate to 0.1 %.
TEST(FeCraigBampton, StiffeningTheMechanismHoldsThePlateAtItsBalls) {
  auto stiffened = [](double s) {
    dynamics::Robot robot = reference_robot();
    dynamics::Structure& st = robot.structure;
    robot.servo.position_gain_Nm_per_rad *= s;
    for (auto* j : {&st.servo_shaft, &st.elbow, &st.ball}) j->translational_N_per_m *= s, j->rotational_Nm_per_rad *= s;
    for (auto* b : {&st.crank, &st.rod}) b->value().youngs_Pa *= s, b->value().shear_Pa *= s;
    return robot;
  };
  loads::VibrationBase unloaded = pad(0.0);
  unloaded.gravity_B_mps2.setZero();
  const dynamics::LinearModel rigid = loads::linearize_case(reference_plant(), unloaded);
  ASSERT_TRUE(rigid.ok) << rigid.error;
  {
    const dynamics::Robot robot = stiffened(100);
    const dynamics::LinearModel hundred = loads::linearize_case(dynamics::Plant(robot), unloaded);
    ASSERT_TRUE(hundred.ok) << hundred.error;
    EXPECT_LT((hundred.K - 100 * rigid.K).norm(), 1e-6 * hundred.K.norm());
  }
  // Each elbow's angle per coordinate: the rod's rotation less the crank's, about the axis.
  MatrixXd elbow_lock = MatrixXd::Zero(rigid.n, rigid.n);
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    const auto& crank = rigid.bodies[1 + 2 * i];
    const auto& rod = rigid.bodies[2 + 2 * i];
    ASSERT_EQ(rod.name, fmt::format("leg{}.rod", i + 1));
    const Eigen::RowVectorXd e = reference_robot().legs[i].axis_B.transpose() * (rod.map.topRows(3) - crank.map.topRows(3));
    elbow_lock += reference_robot().structure.elbow.rotational_Nm_per_rad * e.transpose() * e;
  }
  const double held_Hz = plate().cb.fixed_interface_Hz[0];
  double last_error = std::numeric_limits<double>::infinity();
  std::vector<double> hz;
  for (double s : {1.0, 1e1, 1e2, 1e3, 1e4, 1e5}) {
    dynamics::LinearModel model = rigid;
    model.K *= s;
    model.K_structure *= s;
    const double swinging_Hz = loads::solve_modes(loads::with_flexible_plate(model, stiffened(s), {}, plate())).front().frequency_Hz;
    model.K += s * elbow_lock;
    const dynamics::LinearModel flex = loads::with_flexible_plate(model, stiffened(s), {}, plate());
    const auto modes = loads::solve_modes(flex);
    const double f = modes.front().frequency_Hz;
    const double error = (held_Hz - f) / held_Hz;
    fmt::print("stiffness x {:g}: lowest mode {:.2f} Hz (plate strain share {:.3f}), held {:.2f} Hz ({:+.4f} %); "
               "elbows free {:.2f} Hz\n",
               s, f, plate_share(flex, modes.front().phi, plate()), held_Hz, -100 * error, swinging_Hz);
    EXPECT_GE(error, -1e-6);
    EXPECT_LT(error, last_error);
    last_error = error;
    hz.push_back(f);
  }
  // First order in 1/s at the end (the supports' compliance), and its extrapolation to rigid
  // supports is the held plate.
  const double f4 = hz[hz.size() - 2], f5 = hz.back();
  EXPECT_LT(last_error, 5e-3);
  EXPECT_GT((held_Hz - f4) / (held_Hz - f5), 5.0);
  const double extrapolated = f5 + (f5 - f4) / 9.0;
  fmt::print("extrapolated to rigid supports: {:.2f} Hz ({:+.3f} %)\n", extrapolated, 100 * (extrapolated / held_Hz - 1));
  EXPECT_NEAR(extrapolated, held_Hz, 1e-3 * held_Hz);
}

// Test (b): a stiff plate (E x 1e4: its own modes 100 times higher) leaves the mechanism's
// modes below 2 kHz where the rigid plate has them, to 0.5 %.
TEST(FeCraigBampton, AStiffPlateLeavesTheMechanismsModesAlone) {
  const dynamics::LinearModel rigid = loads::linearize_case(reference_plant(), pad());
  ASSERT_TRUE(rigid.ok) << rigid.error;
  const dynamics::LinearModel flex = loads::with_flexible_plate(rigid, reference_robot(), pad().payload, plate(1e4));
  const auto rm = loads::solve_modes(rigid), fm = loads::solve_modes(flex);
  double worst = 0;
  int compared = 0;
  for (std::size_t k = 0; k < rm.size() && rm[k].frequency_Hz < 2000; ++k, ++compared) {
    const double change = fm[k].frequency_Hz / rm[k].frequency_Hz - 1;
    worst = std::max(worst, std::abs(change));
    EXPECT_LT(std::abs(change), 5e-3) << "mode " << k + 1 << ": " << rm[k].frequency_Hz << " Hz";
  }
  fmt::print("stiff plate: {} modes below 2 kHz, largest change {:.2e}\n", compared, worst);
  EXPECT_GE(compared, 6);
}

// The reference robot's modes-pad with the plate as it is: the numbers docs/fe.md quotes.
TEST(FeCraigBampton, ModesPadRigidAgainstFlexible) {
  const dynamics::LinearModel rigid = loads::linearize_case(reference_plant(), pad());
  ASSERT_TRUE(rigid.ok) << rigid.error;
  const dynamics::LinearModel flex = loads::with_flexible_plate(rigid, reference_robot(), pad().payload, plate());
  const auto rm = loads::solve_modes(rigid), fm = loads::solve_modes(flex);
  for (std::size_t k = 0; k < 14 && k < rm.size(); ++k) {
    fmt::print("mode {:2}: rigid {:9.2f} Hz  flexible {:9.2f} Hz  ({:+.2f} %, plate share {:.2f})\n", k + 1,
               rm[k].frequency_Hz, fm[k].frequency_Hz, 100 * (fm[k].frequency_Hz / rm[k].frequency_Hz - 1),
               plate_share(flex, fm[k].phi, plate()));
  }
  // A flexible plate only softens: every mode at or below its rigid-plate value.
  for (std::size_t k = 0; k < rm.size(); ++k) EXPECT_LE(fm[k].frequency_Hz, rm[k].frequency_Hz * (1 + 1e-9)) << k;
}

// Rigid ball constraints have no bushing for the seats to couple through: refused, saying why.
TEST(FeCraigBampton, NeedsTheBallJointsAsBushings) {
  dynamics::Robot robot = reference_robot();
  robot.structure.joints = false;
  const dynamics::LinearModel rigid = loads::linearize_case(reference_plant(), pad());
  try {
    loads::with_flexible_plate(rigid, robot, pad().payload, plate());
    FAIL() << "a flexible plate on rigid ball constraints was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joints: true"), std::string::npos) << e.what();
  }
}

// The robot file's `structure: {plate: flexible}` reaches every vibration case through
// linearize_case: the reference robot's file with the key added (at the tests' mesh) gives the
// model above, to round-off; without `joints: true` the file is refused at the key.
TEST(FeCraigBampton, TheRobotFileSwitchesItOn) {
  namespace fs = std::filesystem;
  const fs::path reference = studies::reference_robot_path();
  std::ifstream in(reference);
  std::stringstream text;
  text << in.rdbuf();
  const fs::path dir = fs::temp_directory_path() / fmt::format("stewie-fe-cb-{}", ::getpid());
  fs::create_directories(dir);
  fs::create_symlink(fs::absolute(reference.parent_path() / "cad"), dir / "cad");
  auto write = [&](const std::string& name, const std::string& joints) {
    std::string t = text.str();
    const std::string key = "  joints: true";
    const std::size_t at = t.find(key);
    EXPECT_NE(at, std::string::npos);
    t.replace(at, key.size(), fmt::format("  joints: {}\n  plate: flexible\n  plate_mesh_size_mm: {}\n  plate_modes: {}", joints,
                                          units::m_to_mm(kMeshSize_m), kModes));
    std::ofstream(dir / name) << t;
    return (dir / name).string();
  };
  const dynamics::Robot robot = studies::load_robot(write("flexible.yaml", "true"));
  EXPECT_TRUE(robot.structure.plate_flexible);
  const dynamics::Plant plant(robot);
  const dynamics::LinearModel flex = loads::linearize_case(plant, pad());
  ASSERT_TRUE(flex.ok) << flex.error;
  const dynamics::LinearModel rigid = loads::linearize_case(reference_plant(), pad());
  const dynamics::LinearModel direct = loads::with_flexible_plate(rigid, reference_robot(), pad().payload, plate());
  ASSERT_EQ(flex.n, direct.n);
  const auto a = loads::solve_modes(flex), b = loads::solve_modes(direct);
  for (int k = 0; k < 14; ++k) EXPECT_NEAR(a[k].frequency_Hz, b[k].frequency_Hz, 1e-6 * b[k].frequency_Hz) << k;
  try {
    studies::load_robot(write("rigid-balls.yaml", "false"));
    ADD_FAILURE() << "a flexible plate without ball bushings was read";
  } catch (const studies::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("needs joints: true"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stewie
