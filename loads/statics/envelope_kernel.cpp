#include "loads/statics/envelope_kernel.h"

#include <tbb/info.h>

#include <algorithm>
#include <cmath>

#include "geometry/units.h"
#include "loads/statics/quasi_static.h"

namespace stewie::loads::envelope_internal {

int arena_threads(int threads) {
  const int available = tbb::info::default_concurrency();
  return threads > 0 ? std::min(threads, available) : available;
}

Sweep::Sweep(const dynamics::Plant& p, const EnvelopeCase& cs)
    : plant(p), robot(p.robot()), kin(p.kinematics()), link_model(p.kinematics()), c(cs), P(static_cast<int>(cs.payloads_kg.size())),
      D(static_cast<int>(cs.directions.size())), M(cs.magnitude_g.steps), nr(cs.roll_rad.steps),
      np(cs.pitch_rad.steps), nh(cs.heave_m.steps) {
  for (int p = 0; p < P; ++p) masses.push_back(dynamics::MovingMasses::of(robot, c.payload(p)));
  for (int m = 0; m < M; ++m) {
    mags_g.push_back(c.magnitude_g.at(m));
    // The largest magnitude (the first of equal ones): every stress is homogeneous in it.
    if (m == 0 || mags_g[m] > mags_g[m_max]) m_max = m;
  }
  gravity.resize(static_cast<std::size_t>(D) * M);
  for (int d = 0; d < D; ++d)
    for (int m = 0; m < M; ++m) gravity[d * M + m] = c.directions[d] * (mags_g[m] * units::kStandardGravity_mps2);
  links = c.link_stress && (robot.structure.crank.has_value() || robot.structure.rod.has_value()) &&
          mags_g[m_max] > 0.0;
}

PoseState Sweep::solve_pose(int pose) const {
  PoseState s;
  const dynamics::KinematicsResult r = kin.inverse(roll(pose), pitch(pose), heave(pose));
  if (!r.ok) {
    // inverse() fills the configuration only when every leg reaches: then it was the travel.
    s.status = kin.check_travel(r.config.servo_rad).empty() ? PoseStatus::kUnreachable : PoseStatus::kBeyondTravel;
    return s;
  }
  s.config = r.config;
  if (!(kin.locked_conditioning(s.config) >= kSingularConditioning)) return s.status = PoseStatus::kSingular, s;
  s.geometry = dynamics::JointGeometry::of(kin, s.config);
  const dynamics::BodyPoses bodies = kin.body_poses(s.config);
  s.unit.resize(P);
  for (int p = 0; p < P; ++p) {
    UnitResponses& u = s.unit[p];
    for (int k = 0; k < 3; ++k) {
      const dynamics::ReactionSolution sol =
          dynamics::solve_reactions(s.geometry, dynamics::static_loads(masses[p], bodies, Vector3d::Unit(k), Vector3d::Zero()));
      u.torque.col(k) = sol.servo_torque_Nm;
      for (int j = 0; j < kNumJoints; ++j) {
        u.force.block<3, 1>(3 * j, k) = sol.joints[j].force_B_N;
        u.moment.block<3, 1>(3 * j, k) = sol.joints[j].moment_B_Nm;
      }
    }
    if (!u.torque.allFinite() || !u.force.allFinite() || !u.moment.allFinite()) {
      return s.status = PoseStatus::kSingular, s;
    }
  }
  s.status = PoseStatus::kOk;
  return s;
}

std::vector<dynamics::JointReaction> Sweep::joints_at(const PoseState& s, int payload, const Vector3d& g) const {
  const UnitResponses& u = s.unit[payload];
  std::vector<dynamics::JointReaction> out(kNumJoints);
  for (int j = 0; j < kNumJoints; ++j) {
    const int leg = dynamics::joint_leg(j);
    dynamics::JointReaction& r = out[j];
    r.id = j;
    switch (dynamics::joint_type(j)) {
      case dynamics::JointType::kServo: r.p_BJ_B = s.geometry.p_S[leg], r.axis_B = s.geometry.axis[leg]; break;
      case dynamics::JointType::kElbow: r.p_BJ_B = s.geometry.p_E[leg], r.axis_B = s.geometry.axis[leg]; break;
      case dynamics::JointType::kBall: r.p_BJ_B = s.geometry.p_ball[leg]; break;
    }
    r.force_B_N = u.force.block<3, 3>(3 * j, 0) * g;
    r.moment_B_Nm = u.moment.block<3, 3>(3 * j, 0) * g;
  }
  return out;
}

LinkStressSummary Sweep::link_summary(const PoseState& s, int payload, const Vector3d& g) const {
  return link_model.stress_summary(s.config, joints_at(s, payload, g), g, c.strength);
}

}  // namespace stewie::loads::envelope_internal
