#include "loads/quasi_static.h"

#include <cmath>
#include <fmt/format.h>

namespace stewie::loads {
namespace {
// Below this sigma_min/sigma_max the locked mechanism is singular: the plate could move with
// the servos held and the reactions are unbounded. Well-conditioned poses of STEWIE sit near
// 0.1; 1e-8 leaves room for poses that are merely poor, which show as large forces.
constexpr double kSingularConditioning = 1e-8;
// Loop closure from the kinematics is at round-off (~1e-15 m); 1e-9 m flags a real failure.
constexpr double kMaxConstraintError_m = 1e-9;
}  // namespace

dynamics::KinematicsResult resolve_pose(const dynamics::Kinematics& kin, const PoseSpec& pose) {
  if (pose.kind == PoseSpec::Kind::kServoAngles) return kin.forward(pose.servo_rad);
  return kin.inverse(pose.roll_rad, pose.pitch_rad, pose.heave_m);
}

CaseResult evaluate(const dynamics::Model& model, const QuasiStaticCase& c) {
  CaseResult out;
  out.input = c;
  const dynamics::Robot& robot = model.robot();
  auto fail = [&](const std::string& why) {
    out.ok = false;
    out.pass = false;
    out.error = fmt::format("case '{}': {}", c.name, why);
    return out;
  };

  const dynamics::KinematicsResult pose = resolve_pose(model.kinematics(), c.pose);
  if (!pose.ok) return fail(pose.error);
  out.config = pose.config;
  out.plate_rpy_rad = dynamics::rpy_from_rotation(pose.config.plate.R_BP);
  out.checks.locked_conditioning = model.kinematics().locked_conditioning(pose.config);
  if (out.checks.locked_conditioning < kSingularConditioning) {
    return fail(fmt::format("the pose is singular (conditioning {:.2e}): with the servos held the "
                            "plate is not fixed, so the reactions are unbounded",
                            out.checks.locked_conditioning));
  }

  dynamics::StaticLoad load;
  load.gravity_B_mps2 = c.gravity_B_mps2;
  // A point mass at rest under apparent gravity g loads its point with m g.
  load.plate_force_B_N = c.plate_force_B_N + c.payload_kg * c.gravity_B_mps2;
  const dynamics::StaticSolution sol = model.solve_static(pose.config, load);
  out.checks.constraint_error_m = sol.constraint_error_m;
  out.checks.plate_free_reaction_N = sol.plate_free_reaction.tail<3>().norm();
  if (sol.constraint_error_m > kMaxConstraintError_m) {
    return fail(fmt::format("the mechanism does not close at this pose (loop error {:.3e} m)",
                            sol.constraint_error_m));
  }
  for (const auto& j : sol.joints) {
    if (!j.force_B_N.allFinite() || !j.moment_B_Nm.allFinite())
      return fail("the static solution is not finite: the pose is singular");
  }
  out.joints = sol.joints;

  // Equilibrium of the whole mechanism: the base (through the three servo joints) carries the
  // weight of every moving body, the payload and the plate force.
  const double m_moving = dynamics::moving_mass_kg(robot);
  const Eigen::Vector3d external = (m_moving + c.payload_kg) * c.gravity_B_mps2 + c.plate_force_B_N;
  Eigen::Vector3d through_servos = Eigen::Vector3d::Zero();
  Eigen::Vector3d on_plate = Eigen::Vector3d::Zero();
  for (const auto& j : sol.joints) {
    if (j.parent == "base") through_servos += j.force_B_N;
    if (j.child == "plate") on_plate += j.force_B_N;
  }
  const double scale = std::max(external.norm(), 1e-12);
  out.checks.equilibrium_residual = (through_servos + external).norm() / scale;

  bool pass = true;
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    ServoMargin s;
    s.name = robot.legs[i].name;
    s.torque_Nm = sol.servo_torque_Nm[i];
    s.stall_torque_Nm = robot.servo.stall_torque_Nm;
    s.margin = margin_of_safety(s.stall_torque_Nm, c.factor_of_safety, std::abs(s.torque_Nm));
    pass = pass && s.margin >= 0.0;
    out.servos.push_back(s);
  }
  out.capacity.allowable_N = robot.capacity_N;
  out.capacity.applied_N = on_plate.norm();
  out.capacity.margin = margin_of_safety(robot.capacity_N, c.factor_of_safety, out.capacity.applied_N);
  pass = pass && out.capacity.margin >= 0.0;
  out.ok = true;
  out.pass = pass;
  return out;
}

}  // namespace stewie::loads
