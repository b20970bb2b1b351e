// Quasi-static reactions against independent answers: whole-body and per-body equilibrium,
// virtual work through the tool's own forward kinematics, symmetry and a hand-checked sign.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "dynamics/kinematics.h"
#include "geometry/mass_properties.h"
#include "geometry/units.h"
#include "loads/statics/quasi_static.h"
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
  p.heave_m = units::mm_to_m(heave_mm);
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

namespace stewie::loads {
namespace {

// ---- A payload body in the sizing: a hand statics, written here ---------------------------
//
// The 3-RRS at rest, solved from free bodies with nothing of the tool but its kinematics (where
// the joints are) and its mass properties. Unknowns: F_i, the force rod i puts on the plate.
//   plate + payload:  sum F_i + W_plate + W_payload = 0
//                     sum (p_ball_i - p_P) x F_i + (c_plate - p_P) x W_plate + (c_Q - p_P) x W_payload = 0
//   rod i (the elbow pin carries no moment about its axis a_i):
//                     a_i . [(p_ball_i - p_E_i) x F_i - (c_rod_i - p_E_i) x W_rod] = 0
// Nine equations, nine unknowns. Then down each leg: the crank gets W_rod - F_i at the elbow and
// the moment -M_elbow, with M_elbow = (p_ball - p_E) x F_i - (c_rod - p_E) x W_rod what the
// crank puts on the rod; the servo joint holds the rest: F_S = F_i - W_rod - W_crank and
// M_S = -[(p_E - p_S) x (W_rod - F_i) - M_elbow + (c_crank - p_S) x W_crank], its a-component the
// servo torque. The payload's height enters through c_Q: under a lateral load its weight has a
// moment about the plate point, m g h, that a point payload at the plate does not.
struct HandStatics {
  std::array<Vector3d, 3> ball_on_plate_N, servo_force_N, servo_moment_Nm;
  Vector3d servo_torque_Nm;
};

HandStatics hand_statics(const dynamics::Robot& robot, const dynamics::Configuration& config, const Vector3d& g,
                         double payload_kg, const Vector3d& p_PQ_P) {
  const dynamics::Kinematics kin(robot);
  const dynamics::BodyPoses poses = kin.body_poses(config);
  const auto plate = geometry::body_mass_properties(robot.plate);
  const auto rod = geometry::body_mass_properties(robot.rod);
  const auto crank = geometry::body_mass_properties(robot.crank);
  const Vector3d p_P = poses.X_BP.translation();
  const Vector3d c_plate = poses.X_BP * plate.p_BoBcm_B, c_Q = poses.X_BP * p_PQ_P;
  const Vector3d W_plate = plate.mass_kg * g, W_payload = payload_kg * g, W_rod = rod.mass_kg * g, W_crank = crank.mass_kg * g;
  auto skew = [](const Vector3d& v) {
    Eigen::Matrix3d S;
    S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return S;
  };
  Eigen::Matrix<double, 9, 9> A = Eigen::Matrix<double, 9, 9>::Zero();
  Eigen::Matrix<double, 9, 1> b = Eigen::Matrix<double, 9, 1>::Zero();
  std::array<Vector3d, 3> p_ball, p_E, a, c_rod;
  for (int i = 0; i < 3; ++i) {
    p_ball[i] = kin.ball_point_B(i, config.plate);
    p_E[i] = poses.X_BR[i].translation();
    a[i] = robot.legs[i].axis_B;
    c_rod[i] = poses.X_BR[i] * rod.p_BoBcm_B;
    A.block<3, 3>(0, 3 * i) = Eigen::Matrix3d::Identity();
    A.block<3, 3>(3, 3 * i) = skew(p_ball[i] - p_P);
    // a . ((p_ball - p_E) x F) = (a x (p_ball - p_E)) . F
    A.block<1, 3>(6 + i, 3 * i) = a[i].cross(p_ball[i] - p_E[i]).transpose();
    b(6 + i) = a[i].dot((c_rod[i] - p_E[i]).cross(W_rod));
  }
  b.segment<3>(0) = -(W_plate + W_payload);
  b.segment<3>(3) = -((c_plate - p_P).cross(W_plate) + (c_Q - p_P).cross(W_payload));
  const Eigen::Matrix<double, 9, 1> F = A.fullPivLu().solve(b);
  HandStatics h;
  for (int i = 0; i < 3; ++i) {
    const Vector3d Fi = F.segment<3>(3 * i);
    const Vector3d p_S = robot.legs[i].p_BS_B, c_crank = poses.X_BC[i] * crank.p_BoBcm_B;
    const Vector3d M_elbow = (p_ball[i] - p_E[i]).cross(Fi) - (c_rod[i] - p_E[i]).cross(W_rod);
    h.ball_on_plate_N[i] = Fi;
    h.servo_force_N[i] = Fi - W_rod - W_crank;
    h.servo_moment_Nm[i] = -((p_E[i] - p_S).cross(W_rod - Fi) - M_elbow + (c_crank - p_S).cross(W_crank));
    h.servo_torque_Nm[i] = h.servo_moment_Nm[i].dot(a[i]);
  }
  return h;
}

// The largest payload mass by hand, from the hand statics at 0 and 1 kg (every load is affine
// in the mass): the servos against their allowable with the case's factor (closed form), the
// ball pull-out against its allowable with the ultimate factor (closed form), and the servo
// shafts' von Mises stress against yield and ultimate (a quadratic in the mass on each side of
// the crank). Returns the smallest, and what it is.
std::pair<double, std::string> hand_max_payload(const dynamics::Robot& robot, const dynamics::Configuration& config,
                                                const Vector3d& g, const Vector3d& p_PQ_P, double fos, const StrengthFactors& sf) {
  const HandStatics h0 = hand_statics(robot, config, g, 0.0, p_PQ_P), h1 = hand_statics(robot, config, g, 1.0, p_PQ_P);
  double best = std::numeric_limits<double>::infinity();
  std::string what;
  auto take = [&](double m, const std::string& w) {
    if (m >= 0.0 && m < best) best = m, what = w;
  };
  // |x0 + m dx| = limit, the first positive crossing.
  auto affine = [&](double x0, double dx, double limit, const std::string& w) {
    if (dx > 0) take((limit - x0) / dx, w);
    if (dx < 0) take((-limit - x0) / dx, w);
  };
  const double tau_allow = robot.servo.allowable_torque_Nm() / fos;
  const Vector3d n = config.plate.R_BP.col(2);
  for (int i = 0; i < 3; ++i) {
    const double t0 = h0.servo_torque_Nm[i], dt = h1.servo_torque_Nm[i] - t0;
    affine(t0, dt, tau_allow, "servo " + robot.legs[i].name);
    // Pull-out: the rod pulling the ball away from the plate, against the normal.
    if (robot.allowables.ball_pullout_N > 0) {
      const double p0 = -h0.ball_on_plate_N[i].dot(n), dp = -h1.ball_on_plate_N[i].dot(n) - p0;
      if (dp > 0) take((robot.allowables.ball_pullout_N / sf.ultimate - p0) / dp, robot.legs[i].name + ".ball pull-out");
    }
    if (robot.servo_shaft) {
      const dynamics::ServoShaft& sh = *robot.servo_shaft;
      const Vector3d a = robot.legs[i].axis_B;
      const double k = 16.0 / (units::kPi * std::pow(sh.diameter_m, 3));  // tau = k T, sigma = 2 k M
      const double limit = std::min(sh.yield_Pa / sf.yield, sh.ultimate_Pa / sf.ultimate);
      for (double side : {-1.0, 1.0}) {
        // The moment at the bearing, side x bearing_to_horn along the axis from the crank.
        auto at_bearing = [&](const HandStatics& h) {
          const Vector3d M = h.servo_moment_Nm[i] - side * sh.bearing_to_horn_m * a.cross(h.servo_force_N[i]);
          return Vector3d(M - M.dot(a) * a);
        };
        const Vector3d B0 = at_bearing(h0), dB = at_bearing(h1) - B0;
        const double T0 = h0.servo_torque_Nm[i], dT = h1.servo_torque_Nm[i] - T0;
        // k^2 (4 |B0 + m dB|^2 + 3 (T0 + m dT)^2) = limit^2: q2 m^2 + q1 m + q0 = 0.
        const double q2 = 4 * dB.squaredNorm() + 3 * dT * dT, q1 = 2 * (4 * B0.dot(dB) + 3 * T0 * dT),
                     q0 = 4 * B0.squaredNorm() + 3 * T0 * T0 - std::pow(limit / k, 2);
        const double disc = q1 * q1 - 4 * q2 * q0;
        if (q2 > 0 && disc >= 0) take((-q1 + std::sqrt(disc)) / (2 * q2), robot.legs[i].name + ".servo_shaft");
      }
    }
  }
  return {best, what};
}

QuasiStaticCase tall_payload_case(const Vector3d& n_g, double mass_kg, const Vector3d& p_PQ_P) {
  QuasiStaticCase c = make_case(n_g, mass_kg, Vector3d::Zero());
  c.payload.p_PQ_P = p_PQ_P;
  c.payload.I_Q_P = Eigen::Vector3d(1.0e-3, 1.0e-3, 0.6e-3).asDiagonal();  // about a 60 mm tall, 50 mm wide can
  return c;
}

TEST(Sizing, TheHandStaticsIsSimbodysForATallPayload) {
  // The hand statics above against Simbody's (the payload welded to the plate), so that the
  // sizing test below compares two independent solves. Round-off: 1e-9 of the loads.
  for (const Vector3d& n_g : {Vector3d(8, 0, -1), Vector3d(0, 8, -1), Vector3d(3, -2, -9)}) {
    const QuasiStaticCase c = tall_payload_case(n_g, 1.2, Vector3d(0.003, -0.002, 0.040));
    const QuasiStaticOutcome o = evaluate(reference_plant(), c);
    ASSERT_TRUE(o.ok()) << o.error;
    const HandStatics h = hand_statics(reference_robot(), o.config, c.gravity_B_mps2, 1.2, c.payload.p_PQ_P);
    const double scale = std::abs(o.weakest_servo().torque_Nm) + 1e-3;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(h.servo_torque_Nm[i], o.servos[i].torque_Nm, 1e-9 * scale) << n_g.transpose() << " leg " << i;
      const auto& ball = joint(o, reference_robot().legs[i].name + ".ball");
      EXPECT_LT((h.ball_on_plate_N[i] - ball.force_B_N).norm(), 1e-9 * (ball.force_B_N.norm() + 1.0));
      const auto& servo = joint(o, reference_robot().legs[i].name + ".servo");
      EXPECT_LT((h.servo_force_N[i] - servo.force_B_N).norm(), 1e-9 * (servo.force_B_N.norm() + 1.0));
      EXPECT_LT((h.servo_moment_Nm[i] - servo.moment_B_Nm).norm(), 1e-9 * (servo.moment_B_Nm.norm() + 1e-3));
    }
  }
}

TEST(Sizing, ATallPayloadUnderLateralLoadIsSizedAsTheBodyNotAPointAtThePlate) {
  // The case: 1.2 kg, 40 mm above the plate point, 8 g lateral (and 1 g down). On the
  // starter robot (MG996R, 25 mm cranks) the servos limit the body, and a point at the plate
  // (the old sizing) would carry half as much again; on STEWIE its servo shafts limit both, the
  // body a little less. The tool's answer against the hand statics and root finding above:
  // two solves of the same statics, 1e-9 relative.
  const dynamics::Robot starter = studies::load_robot(std::string(STEWIE_SOURCE_DIR) + "/studies/templates/robot.yaml");
  const dynamics::Plant starter_plant(starter);
  const Vector3d n_g(0, 8, -1), com(0, 0, 0.040);
  for (const dynamics::Plant* plant : {&starter_plant, &reference_plant()}) {
    const dynamics::Robot& robot = plant->robot();
    const QuasiStaticCase body = tall_payload_case(n_g, 1.2, com);
    const QuasiStaticOutcome o = evaluate(*plant, body);
    ASSERT_TRUE(o.ok() && o.sizing && o.sizing->max_payload_kg) << o.error;
    const double m_tool = *o.sizing->max_payload_kg;
    const auto [m_hand, what] = hand_max_payload(robot, o.config, body.gravity_B_mps2, com, body.factor_of_safety, body.strength);
    const auto [m_point, what_point] =
        hand_max_payload(robot, o.config, body.gravity_B_mps2, Vector3d::Zero(), body.factor_of_safety, body.strength);
    std::printf("%s, 8 g lateral: the body 40 mm up %.4f kg (hand %.4f kg, %s; tool: %s); a point at the plate %.4f kg (hand, %s)\n",
                robot.name.c_str(), m_tool, m_hand, what.c_str(), o.sizing->max_payload_limited_by.c_str(), m_point,
                what_point.c_str());
    EXPECT_NEAR(m_tool, m_hand, 1e-9 * m_hand) << o.sizing->max_payload_limited_by << " vs " << what;
    EXPECT_EQ(o.sizing->max_payload_limited_by, what);
    EXPECT_LT(m_hand, m_point);
    // The point case through the tool gives the point answer (payload_kg: a point at the plate).
    const QuasiStaticOutcome p = evaluate(*plant, make_case(n_g, 1.2, Vector3d::Zero()));
    ASSERT_TRUE(p.sizing && p.sizing->max_payload_kg);
    EXPECT_NEAR(*p.sizing->max_payload_kg, m_point, 1e-9 * m_point);
    // Flown: the body at the answer has its governing margin at 0 (a fresh Simbody solve).
    QuasiStaticCase at = body;
    at.payload = scaled_payload(body.payload, m_tool);
    EXPECT_NEAR(evaluate(*plant, at).governing.margin, 0.0, 1e-9);
  }
  // On the starter robot the height matters most: the point would carry over 1.5 times as much.
  const QuasiStaticOutcome o = evaluate(starter_plant, tall_payload_case(n_g, 1.2, com));
  const QuasiStaticOutcome p = evaluate(starter_plant, make_case(n_g, 1.2, Vector3d::Zero()));
  EXPECT_GT(*p.sizing->max_payload_kg, 1.5 * *o.sizing->max_payload_kg);
}

TEST(Sizing, TheScaledPayloadKeepsTheCentreOfMassAndScalesTheInertia) {
  dynamics::Payload p;
  p.mass_kg = 2.0;
  p.p_PQ_P = Vector3d(0.01, 0.02, 0.03);
  p.I_Q_P = Eigen::Vector3d(4e-3, 6e-3, 8e-3).asDiagonal();
  const dynamics::Payload q = scaled_payload(p, 0.5);
  EXPECT_EQ(q.mass_kg, 0.5);
  EXPECT_EQ(q.p_PQ_P, p.p_PQ_P);
  EXPECT_NEAR(q.I_Q_P(0, 0), 1e-3, 1e-18);
  EXPECT_NEAR(q.I_Q_P(2, 2), 2e-3, 1e-18);
  EXPECT_EQ(scaled_payload(p, 0.0), dynamics::Payload::point(0.0));
}

}  // namespace
}  // namespace stewie::loads

namespace stewie::loads {
namespace {

// ---- A robot without a rated capacity ----------------------------------------------------

TEST(Capacity, ARobotWithoutARatingHasNoCapacityCheckAndTheSameEverythingElse) {
  dynamics::Robot unrated = reference_robot();
  unrated.capacity_N.reset();
  const dynamics::Plant plant(unrated);
  // A case the rating governs on the reference robot: the boost, 12 g with 0.612 kg.
  const QuasiStaticCase c = make_case({0, 0, -12}, 0.612, Vector3d::Zero());
  const QuasiStaticOutcome rated = evaluate(reference_plant(), c), none = evaluate(plant, c);
  ASSERT_TRUE(rated.ok() && none.ok()) << rated.error << none.error;
  EXPECT_TRUE(rated.capacity.rated);
  EXPECT_FALSE(none.capacity.rated);
  EXPECT_EQ(none.capacity.basis, "");
  EXPECT_FALSE(std::isfinite(none.capacity.margin));  // no margin, not a zero one
  EXPECT_NE(none.governing.check, "capacity");
  EXPECT_NE(none.headline.find("no rated capacity"), std::string::npos) << none.headline;
  // The plate load and what the model supports do not depend on a rating.
  EXPECT_EQ(none.capacity.applied_N, rated.capacity.applied_N);
  EXPECT_EQ(none.capacity.model_limited_N, rated.capacity.model_limited_N);
  // Every other margin is the same; the governing one is the smallest of them.
  for (int i = 0; i < 3; ++i) EXPECT_EQ(none.servos[i].margin, rated.servos[i].margin);
  double smallest = std::numeric_limits<double>::infinity();
  for (const auto& s : none.servos) smallest = std::min(smallest, s.margin);
  for (const auto& L : none.links) {
    if (L.has_section) smallest = std::min({smallest, L.margin_yield, L.margin_ultimate, L.buckling ? L.buckling->margin : smallest});
  }
  for (const auto& sh : none.servo_shafts) smallest = std::min({smallest, sh.margin_yield, sh.margin_ultimate});
  for (const auto& jc : none.joint_checks) smallest = std::min(smallest, jc.margin);
  EXPECT_EQ(none.governing.margin, smallest);
  EXPECT_EQ(none.pass(), smallest >= 0.0);
  // The sizing is never limited by a capacity it does not have.
  ASSERT_TRUE(none.sizing);
  EXPECT_EQ(none.sizing->max_payload_limited_by.find("capacity"), std::string::npos) << none.sizing->max_payload_limited_by;
  // A per-leg basis without a rating is no rating either.
  unrated.capacity_basis = dynamics::Robot::CapacityBasis::kPerLeg;
  const QuasiStaticOutcome per_leg = evaluate(dynamics::Plant(unrated), c);
  EXPECT_FALSE(per_leg.capacity.rated);
  EXPECT_EQ(per_leg.capacity.applied_N, rated.capacity.applied_N);  // the plate load, along the normal
}

TEST(Capacity, WhereTheRatingGovernedTheCaseTheUnratedRobotIsGovernedByItsParts) {
  // A small load the SG-90s carry easily, on a robot rated for only 1 N: the rating fails the
  // case; without the rating the same case passes.
  dynamics::Robot low = reference_robot();
  low.capacity_N = 1.0;
  low.capacity_includes_factor_of_safety = true;
  dynamics::Robot unrated = reference_robot();
  unrated.capacity_N.reset();
  const QuasiStaticCase c = make_case({0, 0, -1}, 0.05, Vector3d::Zero());
  const QuasiStaticOutcome a = evaluate(dynamics::Plant(low), c), b = evaluate(dynamics::Plant(unrated), c);
  EXPECT_EQ(a.governing.check, "capacity");
  EXPECT_FALSE(a.pass());
  EXPECT_NEAR(a.capacity.margin, 1.0 / a.capacity.applied_N - 1.0, 1e-12);
  EXPECT_TRUE(b.pass()) << b.headline;
  EXPECT_NE(b.governing.check, "capacity");
}

}  // namespace
}  // namespace stewie::loads
