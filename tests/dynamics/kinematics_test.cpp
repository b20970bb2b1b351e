// Kinematics: inverse and forward agree with each other, with the geometry's closed forms, and
// with Simbody's own Assembler.
#include <gtest/gtest.h>

#include "geometry/units.h"
#include "tests/test_support.h"

namespace stewie::dynamics {
namespace {
using Eigen::Vector3d;
using testing::reference_plant;
using testing::reference_robot;
using units::deg_to_rad;

// Newton stops at 1e-14 m residuals; 1e-11 m / 1e-10 rad allows for conditioning (~10).
constexpr double kLength_m = 1e-11;
constexpr double kAngle_rad = 1e-10;

TEST(Kinematics, HomeIsLevelCentredAndAtTheDrawnHeight) {
  const Kinematics kin(reference_robot());
  const Robot& r = reference_robot();
  // Rod vertical at home (ball radius = servo radius + crank): plate point at L + ball drop.
  EXPECT_NEAR(kin.home().p_BP_B.z(), r.rod_length_m - r.legs[0].p_PBall_P.z(), kLength_m);
  EXPECT_NEAR(kin.home().p_BP_B.head<2>().norm(), 0.0, kLength_m);
  EXPECT_LT((kin.home().R_BP - Eigen::Matrix3d::Identity()).norm(), kAngle_rad);
}

TEST(Kinematics, InverseThenForwardReturnsThePose) {
  const Kinematics kin(reference_robot());
  for (const Vector3d& rph : {Vector3d(0, 0, 0), Vector3d(5, 0, 0), Vector3d(0, -7, 2e-3),
                              Vector3d(4, 4, -3e-3), Vector3d(-8, 3, 1e-3)}) {
    const KinematicsResult ik = kin.inverse(deg_to_rad(rph.x()), deg_to_rad(rph.y()), rph.z());
    ASSERT_TRUE(ik.ok) << ik.error;
    const KinematicsResult fk = kin.forward(ik.config.servo_rad);
    ASSERT_TRUE(fk.ok) << fk.error;
    EXPECT_LT((fk.config.plate.p_BP_B - ik.config.plate.p_BP_B).norm(), kLength_m);
    EXPECT_LT((fk.config.plate.R_BP - ik.config.plate.R_BP).norm(), kAngle_rad);
    const Vector3d rpy = rpy_from_rotation(fk.config.plate.R_BP);
    EXPECT_NEAR(rpy.x(), deg_to_rad(rph.x()), kAngle_rad);
    EXPECT_NEAR(rpy.y(), deg_to_rad(rph.y()), kAngle_rad);
    // Every rod has its length and every ball sits in its leg plane.
    for (int i = 0; i < kNumLegs; ++i) {
      const Vector3d ball = kin.ball_point_B(i, fk.config.plate);
      EXPECT_NEAR((ball - kin.elbow_point_B(i, fk.config.servo_rad[i])).norm(),
                  reference_robot().rod_length_m, kLength_m);
      EXPECT_NEAR((ball - reference_robot().legs[i].p_BS_B).dot(reference_robot().legs[i].axis_B), 0.0,
                  kLength_m);
    }
  }
}

TEST(Kinematics, PureHeaveMovesEveryCrankEqually) {
  // Closed form: at pure heave h from home with vertical rods at home, every crank satisfies
  // (r cos t - r)^2 + (L + h - r sin t)^2 = L^2 (ball stays above the crank's home tip).
  const Kinematics kin(reference_robot());
  const double r = reference_robot().crank_length_m, L = reference_robot().rod_length_m, h = 3e-3;
  const KinematicsResult ik = kin.inverse(0, 0, h);
  ASSERT_TRUE(ik.ok) << ik.error;
  for (int i = 0; i < kNumLegs; ++i) {
    const double t = ik.config.servo_rad[i];
    EXPECT_NEAR(std::pow(r * std::cos(t) - r, 2) + std::pow(L + h - r * std::sin(t), 2), L * L, 1e-15);
    EXPECT_NEAR(t, ik.config.servo_rad[0], kAngle_rad);
  }
  EXPECT_GT(ik.config.servo_rad[0], 0.0);  // positive servo angle raises the plate
}

TEST(Kinematics, ForwardAgreesWithSimbodyAssembler) {
  const SimbodyModel& model = reference_plant().simbody();
  const Vector3d servo(deg_to_rad(12), deg_to_rad(-8), deg_to_rad(20));
  const KinematicsResult fk = model.kinematics().forward(servo);
  ASSERT_TRUE(fk.ok) << fk.error;
  // Start Simbody from home, not from our answer, so the two are independent.
  const KinematicsResult home = model.kinematics().forward(Vector3d::Zero());
  const PlatePose simbody = model.assemble_with_simbody(servo, home.config);
  // The Assembler is asked for 1e-13 accuracy; 1e-9 m covers its optimiser's stopping rule.
  EXPECT_LT((simbody.p_BP_B - fk.config.plate.p_BP_B).norm(), 1e-9);
  EXPECT_LT((simbody.R_BP - fk.config.plate.R_BP).norm(), 1e-8);
}

TEST(Kinematics, UnreachablePoseSaysWhichLegAndWhy) {
  const Kinematics kin(reference_robot());
  const KinematicsResult far = kin.inverse(0, 0, 0.05);  // 50 mm up: rods cannot reach
  EXPECT_FALSE(far.ok);
  EXPECT_NE(far.error.find("cannot reach"), std::string::npos) << far.error;
  EXPECT_NE(far.error.find("leg1"), std::string::npos) << far.error;
}

TEST(Kinematics, BeyondTravelIsAnErrorNotAClamp) {
  const Kinematics kin(reference_robot());
  const KinematicsResult r = kin.inverse(0, 0, 0.0095);  // needs ~40 deg, travel is +-30
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("beyond its travel [-30.0, 30.0] deg"), std::string::npos) << r.error;
  const KinematicsResult f = kin.forward(Vector3d(deg_to_rad(31), 0, 0));
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.error.find("leg1 servo angle 31.00 deg"), std::string::npos) << f.error;
}

}  // namespace
}  // namespace stewie::dynamics
