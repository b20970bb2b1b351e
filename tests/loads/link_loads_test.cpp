// Link loads against free-body diagrams: each section's loads, built from the child-side joint
// and the outboard weight, must balance the parent-side joint reaction (Simbody's, solved
// independently) and the inboard weight; plus closed forms for the symmetric pad and buckling.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/mass_properties.h"
#include "geometry/units.h"
#include "loads/statics/link_loads.h"
#include "loads/statics/quasi_static.h"
#include "tests/test_support.h"

namespace stewie::loads {
namespace {
using Eigen::Vector3d;
using testing::reference_plant;
using testing::reference_robot;

QuasiStaticCase make_case(const Vector3d& n_g, double payload_kg, double roll_deg, double pitch_deg) {
  QuasiStaticCase c;
  c.name = "links";
  c.gravity_B_mps2 = n_g * units::kStandardGravity_mps2;
  c.payload = dynamics::Payload::point(payload_kg);
  c.pose.roll_rad = units::deg_to_rad(roll_deg);
  c.pose.pitch_rad = units::deg_to_rad(pitch_deg);
  return c;
}

const dynamics::JointReaction& joint(const QuasiStaticOutcome& o, int id) {
  for (const auto& j : o.joints)
    if (j.id == id) return j;
  throw std::runtime_error("no joint");
}

TEST(LinkLoads, EverySectionBalancesTheInboardFreeBody) {
  // Cut at s, the inboard part [0, s] carries the parent joint's reaction (on it, by the body
  // before) and its weight when the centre of mass lies inboard; the loads beyond the cut must
  // balance them: F_out = -(F_parent + W_in), M_out(c) = -(M_parent + (p_parent - c) x F_parent
  // + (p_com - c) x W_in). The tolerance is Simbody's equilibrium (1e-9 of the loads).
  const dynamics::Robot& robot = reference_robot();
  const auto crank = geometry::body_mass_properties(robot.crank);
  const auto rod = geometry::body_mass_properties(robot.rod);
  for (const QuasiStaticCase& c : {make_case({0, 0, -12}, 0.612, 0, 0), make_case({5, 2, -1}, 0.612, 6, -4),
                                   make_case({-3, 4, 2}, 0.2, -5, 7)}) {
    const QuasiStaticOutcome o = evaluate(reference_plant(), c);
    ASSERT_TRUE(o.ok()) << o.error;
    const auto links = link_loads(robot, o.config, o.joints, c.gravity_B_mps2, StrengthFactors{}, 7);
    ASSERT_EQ(links.size(), 6u);
    const dynamics::BodyPoses poses = reference_plant().kinematics().body_poses(o.config);
    for (int i = 0; i < 3; ++i) {
      for (int which = 0; which < 2; ++which) {
        const LinkResult& L = links[2 * i + which];
        EXPECT_EQ(L.name, robot.legs[i].name + (which == 0 ? ".crank" : ".rod"));
        const auto& parent = joint(o, dynamics::joint_id(i, which == 0 ? dynamics::JointType::kServo : dynamics::JointType::kElbow));
        const Eigen::Isometry3d X = which == 0 ? poses.X_BC[i] : poses.X_BR[i];
        const double m = which == 0 ? crank.mass_kg : rod.mass_kg;
        const Vector3d p_com = X * (which == 0 ? crank.p_BoBcm_B : rod.p_BoBcm_B);
        const Vector3d W = m * c.gravity_B_mps2;
        const Vector3d x = X.linear().col(0);
        const double s_com = (p_com - parent.p_BJ_B).dot(x);
        const double scale = parent.force_B_N.norm() + W.norm();
        for (const LinkSection& sec : L.sections) {
          if (sec.s_m == 0.0) continue;  // the cut at the joint itself: the whole link is "beyond"
          const Vector3d cpt = parent.p_BJ_B + sec.s_m * x;
          // At the centre of mass itself both sides are reported: take the one this row is.
          bool w_in = s_com < sec.s_m;
          if (std::abs(s_com - sec.s_m) < 1e-12) {
            const Vector3d F_without = X.linear().transpose() * -parent.force_B_N;
            w_in = std::abs(sec.axial_N - F_without.x()) > 1e-8 * scale || std::abs(sec.shear_N[0] - F_without.y()) > 1e-8 * scale;
          }
          const Vector3d F = -(parent.force_B_N + (w_in ? W : Vector3d::Zero()));
          const Vector3d M = -(parent.moment_B_Nm + (parent.p_BJ_B - cpt).cross(parent.force_B_N) +
                               (w_in ? (p_com - cpt).cross(W) : Vector3d::Zero()));
          const Vector3d F_L = X.linear().transpose() * F, M_L = X.linear().transpose() * M;
          EXPECT_NEAR(sec.axial_N, F_L.x(), 1e-8 * scale) << L.name << " s " << sec.s_m;
          EXPECT_NEAR(sec.shear_N[0], F_L.y(), 1e-8 * scale);
          EXPECT_NEAR(sec.shear_N[1], F_L.z(), 1e-8 * scale);
          EXPECT_NEAR(sec.torsion_Nm, M_L.x(), 1e-8 * scale * 0.1);
          EXPECT_NEAR(sec.bending_Nm[0], M_L.y(), 1e-8 * scale * 0.1);
          EXPECT_NEAR(sec.bending_Nm[1], M_L.z(), 1e-8 * scale * 0.1);
        }
        // At the parent end the section carries the parent joint's reaction, reversed.
        const Vector3d F0 = X.linear().transpose() * -parent.force_B_N;
        EXPECT_NEAR(L.sections.front().axial_N, F0.x(), 1e-8 * scale) << L.name;
      }
    }
  }
}

TEST(LinkLoads, OnTheSymmetricPadEachRodCarriesAThirdOfThePlateInCompression) {
  // Home pose, rods vertical: just below the ball each rod pushes up a third of the plate and
  // payload (a compression, axial < 0), and the whole stress there is that over the area.
  const dynamics::Robot& robot = reference_robot();
  const QuasiStaticCase c = make_case({0, 0, -1}, 0.612, 0, 0);
  const QuasiStaticOutcome o = evaluate(reference_plant(), c);
  const auto links = link_loads(robot, o.config, o.joints, c.gravity_B_mps2, StrengthFactors{});
  const double plate_kg = geometry::body_mass_properties(robot.plate).mass_kg + 0.612;
  const double third_N = plate_kg * units::kStandardGravity_mps2 / 3.0;
  for (int i = 0; i < 3; ++i) {
    const LinkResult& rod = links[2 * i + 1];
    EXPECT_NEAR(rod.sections.back().axial_N, -third_N, 1e-9 * third_N) << rod.name;
    ASSERT_TRUE(rod.has_section);
    const geometry::Section& s = robot.structure.rod->section;
    EXPECT_GE(rod.sections.back().von_mises_Pa, third_N / s.area_m2 * (1 - 1e-12));
    // Buckling, pinned-pinned: the Al 6061 rod is stockier than the transition slenderness, so
    // Johnson's parabola, written out here from A, r, L, E and sigma_y, against the compression
    // with the ultimate factor.
    ASSERT_TRUE(rod.buckling);
    const double E = robot.structure.rod->youngs_Pa, Sy = robot.structure.rod->yield_Pa;
    const double r_g = std::sqrt(std::min(s.Iy_m4, s.Iz_m4) / s.area_m2), Lr = robot.rod_length_m / r_g;
    const double Pcr = s.area_m2 * Sy * (1.0 - Sy * Lr * Lr / (4.0 * units::kPi * units::kPi * E));
    EXPECT_EQ(rod.buckling->formula, "johnson");
    EXPECT_NEAR(rod.buckling->critical_N, Pcr, 1e-12 * Pcr);
    EXPECT_NEAR(rod.buckling->margin, Pcr / (1.4 * rod.buckling->compression_N) - 1.0, 1e-9);
    EXPECT_GE(rod.buckling->compression_N, third_N * (1 - 1e-9));
  }
}

TEST(LinkLoads, TheWorstStressIsAtAnEndOrTheCentreOfMass) {
  // link_stress_summary evaluates only those stations; a fine sampling finds nothing larger.
  const QuasiStaticCase c = make_case({4, -3, -6}, 0.612, 5, 5);
  const QuasiStaticOutcome o = evaluate(reference_plant(), c);
  const auto fine = link_loads(reference_robot(), o.config, o.joints, c.gravity_B_mps2, StrengthFactors{}, 401);
  double worst = 0.0;
  for (const auto& L : fine) worst = std::max(worst, L.max_von_mises_Pa);
  const LinkStressSummary s = link_stress_summary(reference_robot(), o.config, o.joints, c.gravity_B_mps2, StrengthFactors{});
  EXPECT_NEAR(s.max_von_mises_Pa, worst, 1e-12 * worst);
  EXPECT_FALSE(s.link.empty());
}

}  // namespace
}  // namespace stewie::loads

namespace stewie::loads {
namespace {

TEST(ServoShaft, ItsBendingIsTheCrankFreeBodyAboutTheBearing) {
  // From the other side of the shaft: the crank's own loads other than the shaft (the rod's
  // pull at the elbow and the crank's weight), moved to the bearing, give the moment the shaft
  // carries there. Both sides of the crank are tried, as the check does.
  const dynamics::Robot& robot = reference_robot();
  ASSERT_TRUE(robot.servo_shaft);
  const QuasiStaticCase c = make_case({5, 0, -1}, 0.612, 0, 0);
  const QuasiStaticOutcome o = evaluate(reference_plant(), c);
  ASSERT_EQ(o.servo_shafts.size(), 3u);
  const auto crank = geometry::body_mass_properties(robot.crank);
  const dynamics::BodyPoses poses = reference_plant().kinematics().body_poses(o.config);
  for (int i = 0; i < 3; ++i) {
    const auto& servo = joint(o, dynamics::joint_id(i, dynamics::JointType::kServo));
    const auto& elbow = joint(o, dynamics::joint_id(i, dynamics::JointType::kElbow));
    const Vector3d a = servo.axis_B.normalized();
    const Vector3d W = crank.mass_kg * c.gravity_B_mps2, p_com = poses.X_BC[i] * crank.p_BoBcm_B;
    double bending = 0.0;
    for (double side : {-1.0, 1.0}) {
      const Vector3d pb = servo.p_BJ_B + side * robot.servo_shaft->bearing_to_horn_m * a;
      // The loads on the crank beyond the bearing, less nothing: their moment is what the shaft
      // holds back, reversed.
      const Vector3d M = -elbow.moment_B_Nm + (elbow.p_BJ_B - pb).cross(-elbow.force_B_N) + (p_com - pb).cross(W);
      bending = std::max(bending, (M - M.dot(a) * a).norm());
    }
    EXPECT_NEAR(o.servo_shafts[i].bending_Nm, bending, 1e-8 * std::max(bending, 1e-3)) << i;
    EXPECT_NEAR(std::abs(o.servo_shafts[i].torsion_Nm), std::abs(o.servos[i].torque_Nm), 1e-9);
    // Solid round shaft: 32 M / (pi d^3) and 16 T / (pi d^3).
    const double d3 = std::pow(robot.servo_shaft->diameter_m, 3);
    const double sigma = 32 * bending / (units::kPi * d3), tau = 16 * std::abs(o.servos[i].torque_Nm) / (units::kPi * d3);
    EXPECT_NEAR(o.servo_shafts[i].von_mises_Pa, std::sqrt(sigma * sigma + 3 * tau * tau), 1e-6 * sigma);
  }
  // 5 g sideways bends the SG-90's shaft past its yield: the weak point a lateral load finds.
  EXPECT_LT(o.servo_shafts[0].margin_yield, 0.0);
  EXPECT_EQ(o.governing.check, "servo_shaft");
}

TEST(Capacity, TheModelLimitedLoadPutsTheLimitingElementExactlyAtItsAllowable) {
  // Scale every load of the case by model_limited / plate load and solve again (Simbody): the
  // limiting servo then carries exactly its stall torque.
  QuasiStaticCase c = make_case({0, 0, -6}, 0.612, 3, -2);
  const QuasiStaticOutcome o = evaluate(reference_plant(), c);
  ASSERT_EQ(o.capacity.limiting.rfind("servo", 0), 0u) << o.capacity.limiting;
  double plate_N = 0.0;
  Vector3d on_plate = Vector3d::Zero();
  for (const auto& j : o.joints)
    if (dynamics::joint_type(j.id) == dynamics::JointType::kBall) on_plate += j.force_B_N;
  plate_N = on_plate.norm();
  const double lambda = o.capacity.model_limited_N / plate_N;
  c.gravity_B_mps2 *= lambda;
  const QuasiStaticOutcome at = evaluate(reference_plant(), c);
  double worst = 0.0;
  for (const auto& s : at.servos) worst = std::max(worst, std::abs(s.torque_Nm));
  EXPECT_NEAR(worst, reference_robot().servo.stall_torque_Nm, 1e-9);
  // The reference rating is the whole robot's, with its factor of safety in it: no second
  // factor. Along the plate normal at 6 g the legs carry the plate's and payload's weight.
  EXPECT_EQ(o.capacity.basis, "whole_robot");
  EXPECT_TRUE(o.capacity.includes_factor_of_safety);
  EXPECT_NEAR(o.capacity.margin, o.capacity.allowable_N / o.capacity.applied_N - 1.0, 1e-12);
  // The same robot rated per leg, without a factor in the rating: each rod's axial load
  // against the rating, with the case's factor.
  const dynamics::Robot per_leg =
      dynamics::RobotBuilder(reference_robot()).capacity_basis(dynamics::Robot::CapacityBasis::kPerLeg, false).build();
  const dynamics::Plant plant(per_leg);
  const QuasiStaticOutcome pl = evaluate(plant, make_case({0, 0, -6}, 0.612, 3, -2));
  double axial = 0.0;
  for (const auto& L : pl.links)
    if (L.name.find(".rod") != std::string::npos)
      for (const auto& s : L.sections) axial = std::max(axial, std::abs(s.axial_N));
  EXPECT_NEAR(pl.capacity.applied_N, axial, 1e-12);
  EXPECT_NEAR(pl.capacity.margin, pl.capacity.allowable_N / (1.5 * axial) - 1.0, 1e-12);
}

}  // namespace
}  // namespace stewie::loads

namespace stewie::loads {
namespace {

TEST(ServoAllowable, TheHoldingFractionAndTheDatasheetStallScaleTheMargin) {
  // margin = allowable / (fos x torque) - 1, so (1 + margin) scales with the allowable; the
  // torques themselves (the statics) do not change.
  const QuasiStaticCase c = make_case({0, 0, -6}, 0.612, 0, 0);
  const QuasiStaticOutcome base = evaluate(reference_plant(), c);
  dynamics::ServoSpec s = reference_robot().servo;
  ASSERT_GT(s.datasheet_stall_torque_Nm, 0.0);
  s.holding_fraction = 0.5;
  s.allowable_from_datasheet = true;
  const dynamics::Plant plant(dynamics::RobotBuilder(reference_robot()).servo(s).build());
  const QuasiStaticOutcome held = evaluate(plant, c);
  const double ratio = 0.5 * s.datasheet_stall_torque_Nm / reference_robot().servo.stall_torque_Nm;  // 0.5 x 1.8 / 2.5
  EXPECT_NEAR(ratio, 0.36, 1e-3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(held.servos[i].torque_Nm, base.servos[i].torque_Nm);
    EXPECT_NEAR(1.0 + held.servos[i].margin, ratio * (1.0 + base.servos[i].margin), 1e-12);
  }
}

}  // namespace
}  // namespace stewie::loads

namespace stewie::loads {
namespace {

// Column buckling, pinned-pinned, both branches against formulas written out here. The
// tolerances are round-off (1e-12) except at the transition, where the two branches are
// compared to each other (1e-9, as the issue asks; they agree to round-off).
TEST(Buckling, TheAl6061RodIsBelowTheTransitionSoJohnsonGovernsNotEuler) {
  const dynamics::Robot& robot = reference_robot();
  const dynamics::LinkBeam& b = *robot.structure.rod;
  const geometry::Section& s = b.section;
  const double I = std::min(s.Iy_m4, s.Iz_m4), A = s.area_m2, L = robot.rod_length_m;
  const double E = b.youngs_Pa, Sy = b.yield_Pa;
  // The rod is Al 6061-T6 (68.9 GPa, 276 MPa), a 64 mm rod of about 5 mm diameter.
  EXPECT_EQ(b.material, "Al6061");
  const double r = std::sqrt(I / A), Lr = L / r;
  const double Cc = std::sqrt(2.0 * units::kPi * units::kPi * E / Sy);  // about 70.2 for Al 6061
  EXPECT_NEAR(Lr, 51.0, 1.0);  // the "about 51"
  EXPECT_LT(Lr, Cc);
  const double euler_N = units::kPi * units::kPi * E * I / (L * L);
  const double johnson_N = A * (Sy - Sy * Sy * Lr * Lr / (4.0 * units::kPi * units::kPi * E));
  const Buckling k = column_buckling(s, E, Sy, L);
  EXPECT_EQ(k.formula, "johnson");
  EXPECT_NEAR(k.critical_N, johnson_N, 1e-12 * johnson_N);
  EXPECT_NEAR(k.slenderness, Lr, 1e-12 * Lr);
  EXPECT_NEAR(k.transition_slenderness, Cc, 1e-12 * Cc);
  // The numbers, as a sanity check on the inputs (Euler 5,092 N, Johnson about 3,980 N).
  EXPECT_NEAR(euler_N, 5092.0, 5.0);
  EXPECT_NEAR(johnson_N, 3980.0, 20.0);
  // Johnson lies below both Euler and the squash load A sigma_y.
  EXPECT_LT(k.critical_N, euler_N);
  EXPECT_LT(k.critical_N, A * Sy);
  std::printf("rod L/r %.2f, transition %.2f: Johnson %.1f N, Euler %.1f N\n", Lr, Cc, johnson_N, euler_N);
}

TEST(Buckling, EulerAboveTheTransitionAndBothBranchesMeetThere) {
  const geometry::Section s = geometry::circle_section(0.005);  // a 5 mm round rod
  const double E = 68.9e9, Sy = 276e6;
  const double r = std::sqrt(s.Iy_m4 / s.area_m2);
  const double Cc = std::sqrt(2.0 * units::kPi * units::kPi * E / Sy);
  const double L_t = Cc * r;
  // Above: Euler.
  for (double f : {1.0, 1.5, 3.0}) {
    const double L = f * L_t;
    const Buckling k = column_buckling(s, E, Sy, L);
    EXPECT_EQ(k.formula, "euler") << f;
    const double euler_N = units::kPi * units::kPi * E * s.Iy_m4 / (L * L);
    EXPECT_NEAR(k.critical_N, euler_N, 1e-12 * euler_N) << f;
  }
  // Below: Johnson, down to the squash load at zero length.
  for (double f : {0.2, 0.5, 0.9}) {
    const double L = f * L_t, Lr = L / r;
    const Buckling k = column_buckling(s, E, Sy, L);
    EXPECT_EQ(k.formula, "johnson") << f;
    const double johnson_N = s.area_m2 * Sy * (1.0 - Sy * Lr * Lr / (4.0 * units::kPi * units::kPi * E));
    EXPECT_NEAR(k.critical_N, johnson_N, 1e-12 * johnson_N) << f;
    EXPECT_LT(k.critical_N, units::kPi * units::kPi * E * s.Iy_m4 / (L * L)) << f;
  }
  // At the transition both equal half the squash load (Euler's stress pi^2 E / C_c^2 = sigma_y / 2).
  const Buckling at = column_buckling(s, E, Sy, L_t);
  const Buckling below = column_buckling(s, E, Sy, L_t * (1.0 - 1e-12));
  EXPECT_EQ(below.formula, "johnson");
  EXPECT_NEAR(at.critical_N, 0.5 * s.area_m2 * Sy, 1e-9 * at.critical_N);
  EXPECT_NEAR(below.critical_N, at.critical_N, 1e-9 * at.critical_N);
  // And with equal slopes there: a one-sided difference of each branch.
  const double h = 1e-6 * L_t;
  const double d_euler = (column_buckling(s, E, Sy, L_t + h).critical_N - at.critical_N) / h;
  const double d_johnson = (at.critical_N - column_buckling(s, E, Sy, L_t - h).critical_N) / h;
  EXPECT_NEAR(d_johnson, d_euler, 1e-4 * std::abs(d_euler));
  EXPECT_THROW(column_buckling(s, E, Sy, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace stewie::loads
