// Compliant equilibrium and transients against independent answers: the rigid limit, the
// Simbody statics at the answer, a settled simulation, and the two plants against each other.
#include <gtest/gtest.h>

#include "dynamics/servo_model.h"
#include "geometry/units.h"
#include "loads/transient/transient.h"
#include "tests/test_support.h"

namespace stewie::loads {
namespace {
using Eigen::Vector3d;
using dynamics::Plant;
using testing::reference_plant;
using units::deg_to_rad;

QuasiStaticCase compliant_case(double n_g, double payload_kg, PoseSpec pose = {}) {
  QuasiStaticCase c;
  c.name = "compliant";
  c.gravity_B_mps2 = Vector3d(0, 0, -n_g * units::kStandardGravity_mps2);
  c.payload = dynamics::Payload::point(payload_kg);
  c.pose = pose;
  c.compliant = true;
  return c;
}

PoseSpec tilt(double roll_deg, double pitch_deg, double heave_mm) {
  PoseSpec p;
  p.roll_rad = deg_to_rad(roll_deg);
  p.pitch_rad = deg_to_rad(pitch_deg);
  p.heave_m = units::mm_to_m(heave_mm);
  return p;
}

TEST(Compliant, StiffServosGiveTheRigidAnswer) {
  // kp = 1e6 N m/rad (and no dead band) deflects a servo by tau / kp ~ 1e-7 rad: the compliant
  // torques equal the rigid ones to the torque change over that deflection, ~1e-6 relative.
  dynamics::ServoSpec stiff = dynamics::sg90_servo();
  stiff.position_gain_Nm_per_rad = 1e6;
  stiff.deadband_us = 0.0;
  const dynamics::Robot robot = dynamics::RobotBuilder(testing::reference_robot()).servo(stiff).build();
  const dynamics::Plant plant(robot);
  for (const PoseSpec& pose : {PoseSpec{}, tilt(6, -4, 2)}) {
    QuasiStaticCase c = compliant_case(6, 0.612, pose);
    c.gravity_B_mps2.x() = 2.0;  // a lateral component too
    const QuasiStaticOutcome soft = evaluate(plant, c);
    c.compliant = false;
    const QuasiStaticOutcome rigid = evaluate(plant, c);
    ASSERT_TRUE(soft.ok() && rigid.ok()) << soft.error << rigid.error;
    ASSERT_TRUE(soft.compliant && soft.compliant->equilibrium) << soft.compliant->reason;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(soft.servos[i].torque_Nm, rigid.servos[i].torque_Nm, 1e-6 * std::abs(rigid.servos[i].torque_Nm));
      EXPECT_NEAR(soft.servos[i].deflection_rad, -rigid.servos[i].torque_Nm / 1e6, 1e-9);
    }
    EXPECT_LT(soft.compliant->sag_m, 1e-8);
  }
}

TEST(Compliant, TheServoLawHoldsWhatSimbodySaysTheLoadNeeds) {
  // At the answer, Simbody's rigid statics (locked at the deflected pose) needs exactly the
  // torque the servo law gives at that deflection: KINSOL's residual, recomputed independently.
  const Plant& plant = reference_plant();
  const dynamics::ServoSpec& s = plant.robot().servo;
  for (const double n : {1.0, 3.0, 5.0}) {
    const QuasiStaticOutcome r = evaluate(plant, compliant_case(n, 0.612, tilt(3, -2, 1)));
    ASSERT_TRUE(r.ok()) << r.error;
    ASSERT_TRUE(r.compliant->equilibrium) << r.compliant->reason;
    EXPECT_LT(r.checks.compliant_residual_Nm, 1e-10);
    for (int i = 0; i < 3; ++i) {
      // The deflection follows the servo law: tau = kp (|e| - dead band / 2), e = -deflection.
      const double e = -r.servos[i].deflection_rad;
      const double expected = s.position_gain_Nm_per_rad * (std::abs(e) - 0.5 * s.deadband_rad()) * (e > 0 ? 1 : -1);
      EXPECT_NEAR(r.servos[i].torque_Nm, expected, 1e-10);
    }
    EXPECT_GT(r.compliant->sag_m, 0.0);  // the plate sags under the load
  }
}

TEST(Compliant, AnOverpoweredServoHasNoEquilibriumAndFails) {
  // 12 g on the payload needs 0.414 N m at the pose against the 0.245 N m stall.
  const QuasiStaticOutcome r = evaluate(reference_plant(), compliant_case(12, 0.612));
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.verdict, Verdict::kFail);
  ASSERT_TRUE(r.compliant);
  EXPECT_FALSE(r.compliant->equilibrium);
  EXPECT_NE(r.compliant->reason.find("leg1, leg2, leg3 need 0.4142, 0.4142, 0.4142 N m at the commanded pose, above the "
                                     "0.2452 N m stall"),
            std::string::npos)
      << r.compliant->reason;
  // The rigid torques at the commanded pose are shown with their failing margins.
  EXPECT_NEAR(r.servos[0].torque_Nm, 0.41418, 1e-4);
  EXPECT_LT(r.servos[0].margin, 0.0);
}

TransientCase pad_transient(dynamics::PlantKind plant, double duration_s) {
  TransientCase t;
  t.name = "settle";
  t.duration_s = duration_s;
  t.load_factor_g = Vector3d(0, 0, -1);
  t.base = std::make_shared<const dynamics::BaseMotion>(dynamics::BaseMotion::constant(Vector3d(0, 0, units::kStandardGravity_mps2)));
  t.payload = dynamics::Payload::point(0.612);
  t.plant = plant;
  t.output_hz = 200;
  return t;
}

TEST(Transient, ASettledRunEndsAtTheStaticAndCompliantAnswers) {
  // From rest at the commanded pose under 1 g, the plate sags and settles (servo modes are
  // damped at zeta ~ 0.5). After 1.5 s the residual motion is below 1e-9 rad, so the final
  // torques equal the rigid statics at the final pose (Simbody), and the final pose is the
  // compliant equilibrium (KINSOL), both to 1e-6 of their scale.
  const Plant& plant = reference_plant();
  const QuasiStaticOutcome eq = evaluate(plant, compliant_case(1, 0.612));
  ASSERT_TRUE(eq.compliant && eq.compliant->equilibrium);
  for (const auto kind : {dynamics::PlantKind::kFast, dynamics::PlantKind::kSimbody}) {
    const TransientOutcome r = simulate(plant, pad_transient(kind, 1.5));
    ASSERT_TRUE(r.ok()) << r.error;
    const TransientSample& f = r.samples.back();
    EXPECT_LT(f.rate_radps.cwiseAbs().maxCoeff(), 1e-6);
    dynamics::Configuration final_config = plant.kinematics().forward(f.servo_rad).config;
    dynamics::StaticLoad load;
    load.gravity_B_mps2 = Vector3d(0, 0, -units::kStandardGravity_mps2);
    load.payload = dynamics::Payload::point(0.612);
    const dynamics::StaticSolution st = plant.simbody().solve_static(final_config, load);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(f.torque_Nm[i], st.servo_torque_Nm[i], 1e-6 * 0.0345) << dynamics::plant_name(kind);
      EXPECT_NEAR(f.servo_rad[i], eq.config.servo_rad[i], 1e-6) << dynamics::plant_name(kind);
    }
    EXPECT_TRUE(r.pass());
  }
}

TEST(Transient, AnOverpoweredServoComesToRestWhereKinsolSaysItWill) {
  // At 12 g the servos cannot hold the commanded pose. KINSOL finds where they stop, back-driven
  // until the load needs only the stall torque (the cranks near -60 deg); the simulation,
  // started at the command, falls there and stops. Two independent answers, both to 1e-4 rad
  // (the simulated rest still creeps at 1e-4 rad/s after 1 s).
  const Plant& plant = reference_plant();
  const QuasiStaticOutcome eq = evaluate(plant, compliant_case(12, 0.612));
  ASSERT_TRUE(eq.compliant && eq.compliant->back_driven_rest) << (eq.compliant ? eq.compliant->reason : "");
  TransientCase t = pad_transient(dynamics::PlantKind::kFast, 1.0);
  t.base = std::make_shared<const dynamics::BaseMotion>(dynamics::BaseMotion::constant(Vector3d(0, 0, 12 * units::kStandardGravity_mps2)));
  const TransientOutcome r = simulate(plant, t);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.verdict, Verdict::kFail);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.samples.back().servo_rad[i], eq.compliant->back_driven_rest->servo_rad[i], 1e-4);
    EXPECT_LT(eq.compliant->back_driven_rest->servo_rad[i], deg_to_rad(-55));
    EXPECT_TRUE(r.servo_peaks[i].beyond_travel);
  }
  EXPECT_NEAR(r.samples.front().p_BP_B.z() - r.samples.back().p_BP_B.z(), eq.compliant->sag_m, 1e-5);
}

TEST(Transient, TheFastPlantFollowsSimbodyThroughAStepAndABoost) {
  // The same 0.6 s transient on both plants: a 6 g boost and a 3 mm heave step at 0.2 s. Both
  // integrate the same equations at 1e-8 relative; their servo angles agree to 1e-6 rad and the
  // joint forces to 1e-4 of the peak, far below what any margin resolves. The self-check
  // (accelerations and forces recomputed by the other plant at sampled states) is at round-off.
  const Plant& plant = reference_plant();
  TransientCase t = pad_transient(dynamics::PlantKind::kFast, 0.6);
  t.base = std::make_shared<const dynamics::BaseMotion>(dynamics::BaseMotion::constant(Vector3d(0, 0, 6 * units::kStandardGravity_mps2)));
  ServoStep step;
  step.at_s = 0.2;
  step.pose = tilt(0, 0, 3);
  t.servo_step = step;
  const TransientOutcome fast = simulate(plant, t);
  const double t_rate = t.output_hz;
  t.plant = dynamics::PlantKind::kSimbody;
  const TransientOutcome ref = simulate(plant, t);
  ASSERT_TRUE(fast.ok() && ref.ok()) << fast.error << ref.error;
  ASSERT_EQ(fast.samples.size(), ref.samples.size());
  double d_angle = 0.0, d_force = 0.0, peak = 0.0;
  for (std::size_t k = 0; k < fast.samples.size(); ++k) {
    d_angle = std::max(d_angle, (fast.samples[k].servo_rad - ref.samples[k].servo_rad).cwiseAbs().maxCoeff());
    for (int j = 0; j < dynamics::kNumJoints; ++j) {
      d_force = std::max(d_force, (fast.samples[k].joint_force_B_N[j] - ref.samples[k].joint_force_B_N[j]).norm());
      peak = std::max(peak, ref.samples[k].joint_force_B_N[j].norm());
    }
  }
  EXPECT_LT(d_angle, 1e-6);
  EXPECT_LT(d_force, 1e-4 * peak);
  EXPECT_LT(fast.self_check.worst_relative_difference, 1e-8);
  EXPECT_LT(ref.self_check.worst_relative_difference, 1e-8);
  EXPECT_GE(fast.self_check.sampled, 20);
  // The 3 mm step lifts the plate, less the 1.2 mm it sags under 6 g; it is latched at the
  // frame boundary at 0.2 s, so nothing moves before.
  EXPECT_NEAR(fast.samples.back().p_BP_B.z() - fast.samples.front().p_BP_B.z(), 1.8e-3, 0.3e-3);
  const auto at = [&](double t) { return fast.samples[static_cast<std::size_t>(std::lround(t * t_rate))]; };
  EXPECT_LT(std::abs(at(0.2).servo_rad[0] - at(0.19).servo_rad[0]), 1e-6);  // settled, and not yet stepped
  EXPECT_GT(at(0.21).servo_rad[0], at(0.2).servo_rad[0] + 1e-3);
}

}  // namespace
}  // namespace stewie::loads
