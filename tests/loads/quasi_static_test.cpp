// Quasi-static reactions against independent answers: whole-body and per-body equilibrium,
// virtual work through the tool's own forward kinematics, symmetry and a hand-checked sign.
#include <gtest/gtest.h>

#include "geometry/units.h"
#include "loads/quasi_static.h"
#include "tests/test_support.h"

namespace stewie::loads {
namespace {
using Eigen::Vector3d;
using testing::reference_plant;
using testing::reference_robot;
using units::deg_to_rad;

QuasiStaticCase make_case(const Vector3d& n_g, double payload, const Vector3d& F, PoseSpec pose = {}) {
  QuasiStaticCase c;
  c.name = "test";
  c.gravity_B_mps2 = n_g * units::kStandardGravity_mps2;
  c.payload = dynamics::Payload::point(payload);
  c.plate_force_B_N = F;
  c.pose = pose;
  return c;
}

PoseSpec tilt(double roll_deg, double pitch_deg, double heave_mm) {
  PoseSpec p;
  p.roll_rad = deg_to_rad(roll_deg);
  p.pitch_rad = deg_to_rad(pitch_deg);
  p.heave_m = heave_mm * 1e-3;
  return p;
}

const dynamics::JointReaction& joint(const QuasiStaticOutcome& r, const std::string& name) {
  for (const auto& j : r.joints)
    if (j.name() == name) return j;
  throw std::runtime_error("no joint " + name);
}

// A spread of loads and poses that every equilibrium check runs over.
std::vector<QuasiStaticCase> spread() {
  return {make_case({0, 0, -1}, 0.612, {0, 0, 0}),
          make_case({0, 0, -16}, 0.612, {0, 0, 0}),
          make_case({5, 0, -1}, 0.3, {1, -2, 0}),
          make_case({0, 5, -1}, 0.0, {0, 0, -10}, tilt(8, -3, 2)),
          make_case({3, -2, -9}, 1.0, {4, 4, -4}, tilt(-5, 5, -2)),
          make_case({0.5, 0.2, -12}, 0.612, {0, 0, 0}, tilt(0, -9, 1))};
}

// Relative residual of a sum of O(100 N) terms from a ~1e-12-accurate solver.
constexpr double kEquilibrium = 1e-9;

TEST(QuasiStatic, WholeMechanismEquilibrium) {
  const double m_moving = dynamics::moving_mass_kg(reference_robot());
  for (const auto& c : spread()) {
    const QuasiStaticOutcome r = evaluate(reference_plant(), c);
    ASSERT_TRUE(r.ok()) << r.error;
    // Forces: the three servo joints carry everything.
    const Vector3d load = (m_moving + c.payload.mass_kg) * c.gravity_B_mps2 + c.plate_force_B_N;
    Vector3d servo_sum = Vector3d::Zero();
    for (const auto& j : r.joints)
      if (j.parent() == "base") servo_sum += j.force_B_N;
    EXPECT_LT((servo_sum + load).norm() / load.norm(), kEquilibrium);
    EXPECT_LT(r.checks.equilibrium_residual, kEquilibrium);
    // Moments about the base origin: servo joint moments plus r x F balance every body's weight
    // moment (at its centre of mass) and the plate load's.
    Vector3d moment = Vector3d::Zero();
    for (const auto& j : r.joints)
      if (j.parent() == "base") moment += j.moment_B_Nm + j.p_BJ_B.cross(j.force_B_N);
    const auto& kin = reference_plant().kinematics();
    const auto& robot = reference_robot();
    const auto plate_mp = geometry::body_mass_properties(robot.plate);
    const Vector3d p_plate_cm = r.config.plate.p_BP_B + r.config.plate.R_BP * plate_mp.p_BoBcm_B;
    moment += p_plate_cm.cross(plate_mp.mass_kg * c.gravity_B_mps2);
    moment += r.config.plate.p_BP_B.cross(c.payload.mass_kg * c.gravity_B_mps2 + c.plate_force_B_N);
    const auto crank_mp = geometry::body_mass_properties(robot.crank);
    const auto rod_mp = geometry::body_mass_properties(robot.rod);
    const dynamics::BodyPoses poses = kin.body_poses(r.config);
    for (int i = 0; i < dynamics::kNumLegs; ++i) {
      moment += (poses.X_BC[i] * crank_mp.p_BoBcm_B).cross(crank_mp.mass_kg * c.gravity_B_mps2);
      moment += (poses.X_BR[i] * rod_mp.p_BoBcm_B).cross(rod_mp.mass_kg * c.gravity_B_mps2);
    }
    EXPECT_LT(moment.norm() / (load.norm() * 0.05), kEquilibrium);  // 0.05 m: the robot's size
  }
}

TEST(QuasiStatic, EveryBodyIsInEquilibriumAndTheBallSignIsPinned) {
  const auto& robot = reference_robot();
  const double m_plate = geometry::body_mass_properties(robot.plate).mass_kg;
  const double m_rod = geometry::body_mass_properties(robot.rod).mass_kg;
  const double m_crank = geometry::body_mass_properties(robot.crank).mass_kg;
  for (const auto& c : spread()) {
    const QuasiStaticOutcome r = evaluate(reference_plant(), c);
    ASSERT_TRUE(r.ok()) << r.error;
    const double scale = r.capacity.applied_N + 1.0;
    // Plate: the three ball forces (rod on plate) hold its weight, the payload and the force.
    Vector3d plate = (m_plate + c.payload.mass_kg) * c.gravity_B_mps2 + c.plate_force_B_N;
    for (int i = 1; i <= 3; ++i) plate += joint(r, "leg" + std::to_string(i) + ".ball").force_B_N;
    EXPECT_LT(plate.norm() / scale, kEquilibrium);
    for (int i = 1; i <= 3; ++i) {
      const std::string leg = "leg" + std::to_string(i);
      // Rod: elbow force (crank on rod) + its weight - ball force (rod on plate) = 0.
      const Vector3d rod = joint(r, leg + ".elbow").force_B_N + m_rod * c.gravity_B_mps2 -
                           joint(r, leg + ".ball").force_B_N;
      EXPECT_LT(rod.norm() / scale, kEquilibrium);
      // Crank: servo force (base on crank) + weight - elbow force = 0.
      const Vector3d crank = joint(r, leg + ".servo").force_B_N + m_crank * c.gravity_B_mps2 -
                             joint(r, leg + ".elbow").force_B_N;
      EXPECT_LT(crank.norm() / scale, kEquilibrium);
    }
    // The plate's Free mobilizer carries nothing: the loops take every load.
    EXPECT_LT(r.checks.plate_free_reaction_N / scale, kEquilibrium);
  }
}

TEST(QuasiStatic, ServoTorqueIsTheServoJointMomentAboutItsAxis) {
  // Two Simbody outputs, motion multipliers and mobilizer reactions, must agree; and a pin
  // transmits no moment about its own axis at the elbow.
  for (const auto& c : spread()) {
    const QuasiStaticOutcome r = evaluate(reference_plant(), c);
    ASSERT_TRUE(r.ok()) << r.error;
    for (int i = 0; i < 3; ++i) {
      const std::string leg = "leg" + std::to_string(i + 1);
      const auto& s = joint(r, leg + ".servo");
      EXPECT_NEAR(s.moment_B_Nm.dot(s.axis_B), r.servos[i].torque_Nm, 1e-12);
      const auto& e = joint(r, leg + ".elbow");
      EXPECT_NEAR(e.moment_B_Nm.dot(e.axis_B), 0.0, 1e-12);
    }
  }
}

TEST(QuasiStatic, VirtualWorkThroughOurOwnForwardKinematics) {
  // Zero g and a plate force F: tau = -J^T F, with J = d p_plate / d servo from central
  // differences of Kinematics::forward (never Simbody). Step 1e-6 rad: truncation ~h^2 = 1e-12,
  // round-off ~1e-14 m / 1e-6 = 1e-8 relative; 1e-6 relative leaves a margin of 100.
  const auto& kin = reference_plant().kinematics();
  for (const PoseSpec& pose : {PoseSpec{}, tilt(6, -4, 2), tilt(-3, 8, -3)}) {
    for (const Vector3d& F : {Vector3d(0, 0, -70), Vector3d(12, -7, -30), Vector3d(-5, 9, 20)}) {
      const QuasiStaticOutcome r = evaluate(reference_plant(), make_case({0, 0, 0}, 0, F, pose));
      ASSERT_TRUE(r.ok()) << r.error;
      const double h = 1e-6;
      Eigen::Matrix3d J;
      for (int j = 0; j < 3; ++j) {
        Vector3d plus = r.config.servo_rad, minus = r.config.servo_rad;
        plus[j] += h;
        minus[j] -= h;
        J.col(j) = (kin.forward(plus).config.plate.p_BP_B - kin.forward(minus).config.plate.p_BP_B) / (2 * h);
      }
      const Vector3d tau_vw = -J.transpose() * F;
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(r.servos[i].torque_Nm, tau_vw[i], 1e-6 * tau_vw.cwiseAbs().maxCoeff())
            << "leg" << i + 1 << " F=" << F.transpose();
      }
    }
  }
}

TEST(QuasiStatic, SymmetricLoadGivesEqualTorquesWithTheHandCheckedSign) {
  // Home, zero g, W = 70 N straight down: each vertical rod carries W/3 in compression and
  // the 15 mm horizontal crank needs tau = +W r / 3 = 0.35 N m (positive lifts the crank tip).
  const double W = 70.0, r_crank = reference_robot().crank_length_m;
  const QuasiStaticOutcome r = evaluate(reference_plant(), make_case({0, 0, 0}, 0, {0, 0, -W}));
  ASSERT_TRUE(r.ok()) << r.error;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.servos[i].torque_Nm, W * r_crank / 3.0, 1e-12);
    const auto& ball = joint(r, "leg" + std::to_string(i + 1) + ".ball");
    EXPECT_NEAR(ball.force_B_N.z(), W / 3.0, 1e-10);  // rod pushes the plate up
    EXPECT_LT(ball.force_B_N.head<2>().norm(), 1e-10);
  }
  // Lifting force: torque changes sign.
  const QuasiStaticOutcome up = evaluate(reference_plant(), make_case({0, 0, 0}, 0, {0, 0, W}));
  EXPECT_NEAR(up.servos[0].torque_Nm, -W * r_crank / 3.0, 1e-12);
  // With gravity on every body at home the three torques are still equal (120 deg symmetry).
  const QuasiStaticOutcome g16 = evaluate(reference_plant(), make_case({0, 0, -16}, 0.612, {0, 0, 0}));
  EXPECT_NEAR(g16.servos[0].torque_Nm, g16.servos[1].torque_Nm, 1e-12);
  EXPECT_NEAR(g16.servos[0].torque_Nm, g16.servos[2].torque_Nm, 1e-12);
}

TEST(QuasiStatic, MarginsFollowTheirDefinitionAndSaturationIsNotClamped) {
  const QuasiStaticOutcome r = evaluate(reference_plant(), make_case({0, 0, 0}, 0, {0, 0, -70}));
  const double stall = reference_robot().servo.stall_torque_Nm;
  EXPECT_NEAR(stall, units::kgcm_to_Nm(2.5), 1e-15);
  // The required torque is reported in full even though it exceeds the stall torque.
  EXPECT_GT(r.servos[0].torque_Nm, stall);
  EXPECT_NEAR(r.servos[0].margin, stall / (1.5 * 0.35) - 1.0, 1e-12);
  EXPECT_LT(r.servos[0].margin, 0.0);
  EXPECT_NEAR(r.capacity.applied_N, 70.0, 1e-10);
  // The paper's rating already includes its factor of safety: no second one (docs/loads.md).
  EXPECT_TRUE(reference_robot().capacity_includes_factor_of_safety);
  EXPECT_NEAR(r.capacity.margin, units::kgf_to_N(10.91) / 70.0 - 1.0, 1e-12);
  EXPECT_FALSE(r.pass());
  EXPECT_TRUE(r.ok());
}

TEST(QuasiStatic, UnreachablePoseIsAPerCaseErrorNamingTheCase) {
  QuasiStaticCase c = make_case({0, 0, -1}, 0, {0, 0, 0}, tilt(0, 0, 40));
  c.name = "too-high";
  const QuasiStaticOutcome r = evaluate(reference_plant(), c);
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r.pass());
  EXPECT_NE(r.error.find("case 'too-high'"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("cannot reach"), std::string::npos) << r.error;
  EXPECT_TRUE(r.joints.empty());
}

TEST(QuasiStatic, ServoAnglePoseUsesForwardKinematics) {
  PoseSpec p;
  p.kind = PoseSpec::Kind::kServoAngles;
  p.servo_rad = Vector3d(deg_to_rad(20), deg_to_rad(-10), deg_to_rad(5));
  const QuasiStaticOutcome r = evaluate(reference_plant(), make_case({0, 0, -1}, 0.612, {0, 0, 0}, p));
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_LT((r.config.servo_rad - p.servo_rad).norm(), 1e-15);
  EXPECT_LT(r.checks.equilibrium_residual, kEquilibrium);
}

}  // namespace
}  // namespace stewie::loads

namespace stewie::loads {
namespace {

// Sizing answers, checked by flying them: the payload the case says it can carry, put back
// into the case, brings its governing margin to 0; a servo of the stall torque it says it
// needs has a worst margin of 0. Both through the full evaluate() path (a fresh Simbody solve
// at each payload), not through the affine extrapolation the sizing used.
TEST(Sizing, TheMaxPayloadAndTheServoNeededAreExactlyAtZeroMargin) {
  for (const auto& [n_g, pose] : {std::pair{Vector3d(0, 0, -1), PoseSpec{}}, std::pair{Vector3d(5, 0, -1), tilt(5, 0, 0)},
                                  std::pair{Vector3d(0, 3, -2), tilt(0, -4, 2)}}) {
    QuasiStaticCase c = make_case(n_g, 0.612, Vector3d::Zero(), pose);
    const QuasiStaticOutcome o = evaluate(reference_plant(), c);
    ASSERT_TRUE(o.ok() && o.sizing) << o.error;
    ASSERT_TRUE(o.sizing->max_payload_kg) << o.sizing->max_payload_limited_by;
    const double m = *o.sizing->max_payload_kg;
    c.payload = dynamics::Payload::point(m);
    const QuasiStaticOutcome at = evaluate(reference_plant(), c);
    EXPECT_NEAR(at.governing.margin, 0.0, 1e-9) << n_g.transpose() << " limited by " << o.sizing->max_payload_limited_by;
    c.payload = dynamics::Payload::point(m * 0.999);
    EXPECT_EQ(evaluate(reference_plant(), c).verdict, Verdict::kPass);
    c.payload = dynamics::Payload::point(m * 1.001 + 1e-6);
    EXPECT_EQ(evaluate(reference_plant(), c).verdict, Verdict::kFail);
    // The servo the 0.612 kg case needs.
    dynamics::ServoSpec s = reference_robot().servo;
    s.stall_torque_Nm = o.sizing->servo_torque_needed_Nm;
    const dynamics::Plant sized(dynamics::RobotBuilder(reference_robot()).servo(s).build());
    c.payload = dynamics::Payload::point(0.612);
    EXPECT_NEAR(evaluate(sized, c).weakest_servo().margin, 0.0, 1e-12);
  }
  // At 12 g the robot's own plate and links alone stay within the SG-90's stall, so there is a
  // (small) payload it carries, and a servo limits it before the rated capacity does.
  const QuasiStaticOutcome boost = evaluate(reference_plant(), make_case(Vector3d(0, 0, -12), 0.612, Vector3d::Zero()));
  ASSERT_TRUE(boost.sizing && boost.sizing->max_payload_kg);
  EXPECT_EQ(boost.sizing->max_payload_limited_by.rfind("servo", 0), 0u) << boost.sizing->max_payload_limited_by;
}

}  // namespace
}  // namespace stewie::loads
