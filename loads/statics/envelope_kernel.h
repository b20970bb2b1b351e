#pragma once
// The envelope's kernel (inside loads/statics/envelope*.cpp only): a pose solved once into the
// reactions for a unit gravity along each base axis, so that every case at that pose is a
// 3 x 3 product (the statics is linear in g), and the reducers that keep the worst cases.

#include <Eigen/Core>
#include <array>
#include <limits>
#include <vector>

#include "dynamics/plant.h"
#include "dynamics/reactions.h"
#include "loads/statics/envelope.h"
#include "loads/statics/link_loads.h"

namespace stewie::loads::envelope_internal {
using dynamics::kNumJoints;
using dynamics::kNumLegs;
using Eigen::Matrix3d;
using Eigen::Vector3d;

// The link stress bound holds exactly in arithmetic; this covers the round-off of the
// evaluations it is compared with (~1e-15 relative), with room to spare.
inline constexpr double kBoundSlack = 1e-9;


// The reactions at one pose and payload for a unit apparent gravity (1 m/s^2) along each base
// axis. The statics is linear in g (every load is a weight m g), so a case's reactions are
// these times g: torque = T g, the force at joint j = F.block<3, 3>(3 j, 0) g.
struct UnitResponses {
  Matrix3d torque;                          // row: servo; column: g component
  Eigen::Matrix<double, 3 * kNumJoints, 3> force;
  Eigen::Matrix<double, 3 * kNumJoints, 3> moment;
};

enum class PoseStatus { kOk, kBeyondTravel, kUnreachable, kSingular };

struct PoseState {
  PoseStatus status = PoseStatus::kUnreachable;
  dynamics::Configuration config;
  dynamics::JointGeometry geometry;
  std::vector<UnitResponses> unit;  // per payload
};

// An arena of `threads` (0: every core), never more than this process may run on: under
// mpirun each rank is bound to its cores, and a larger request only makes TBB warn that it is
// ignored.
int arena_threads(int threads);

struct Sweep {
  Sweep(const dynamics::Plant& p, const EnvelopeCase& cs);

  int pose_index(int ir, int ip, int ih) const { return (ir * np + ip) * nh + ih; }
  double roll(int pose) const { return c.roll_rad.at(pose / (nh * np)); }
  double pitch(int pose) const { return c.pitch_rad.at((pose / nh) % np); }
  double heave(int pose) const { return c.heave_m.at(pose % nh); }
  long long index(int pose, int payload, int d, int m) const {
    return ((static_cast<long long>(pose) * P + payload) * D + d) * M + m;
  }

  PoseState solve_pose(int pose) const;

  // Every joint reaction of one case, for the link stresses.
  std::vector<dynamics::JointReaction> joints_at(const PoseState& s, int payload, const Vector3d& g) const;

  // Link utilisation, factor x stress / allowable of the worst link: 1 / (1 + margin).
  LinkStressSummary link_summary(const PoseState& s, int payload, const Vector3d& g) const;
  static double utilisation(const LinkStressSummary& l) {
    return std::isfinite(l.worst_margin_yield) ? 1.0 / (1.0 + l.worst_margin_yield) : 0.0;
  }

  const dynamics::Plant& plant;
  const dynamics::Robot& robot;
  const dynamics::Kinematics& kin;
  const LinkModel link_model;  // built once: link stresses are evaluated per candidate direction
  const EnvelopeCase& c;
  const int P, D, M, nr, np, nh;
  std::vector<dynamics::MovingMasses> masses;
  std::vector<double> mags_g;
  int m_max = 0;
  std::vector<Vector3d> gravity;  // [d * M + m], m/s^2
  bool links = false;
};

// ---- Worst values ----------------------------------------------------------------------

// The largest value and the case that gave it; equal values keep the smaller case index, so
// merging in any order gives the same answer.
struct Best : EnvelopeBest {
  Best() = default;
  explicit Best(const EnvelopeBest& b) : EnvelopeBest(b) {}
  bool beats(double v, long long i) const { return v > value || (v == value && i < index); }
  void consider(double v, long long i, double sv = 0.0) {
    if (beats(v, i)) value = v, index = i, signed_value = sv;
  }
  void merge(const Best& o) {
    if (o.index != std::numeric_limits<long long>::max()) consider(o.value, o.index, o.signed_value);
  }
};

struct Reducer {
  std::array<Best, kNumLegs> servo;   // |torque|
  std::array<Best, kNumJoints> joint; // |force|^2
  Best link;                          // utilisation
  long long cases = 0;
  int poses = 0, beyond_travel = 0, unreachable = 0, singular = 0;
  void merge(const Reducer& o) {
    for (int i = 0; i < kNumLegs; ++i) servo[i].merge(o.servo[i]);
    for (int j = 0; j < kNumJoints; ++j) joint[j].merge(o.joint[j]);
    link.merge(o.link);
    cases += o.cases, poses += o.poses, beyond_travel += o.beyond_travel, unreachable += o.unreachable,
        singular += o.singular;
  }
};

// What the branch and bound keeps of each (pose, payload) from the first pass.
struct LinkSeed {
  std::array<double, 3> unit_utilisation{};  // at g = e_x, e_y, e_z (1 m/s^2)
  double max_bound = -1.0;                   // the largest bound over the directions
  int seed_direction = -1;                   // evaluated in the first pass
};

// u(g) <= sum_k |g_k| u(e_k): the utilisation is even, convex and positively homogeneous in g
// (absolute values and norms of loads linear in g, then a maximum), hence subadditive.
inline double link_bound(const LinkSeed& s, const Vector3d& g) {
  return (std::abs(g.x()) * s.unit_utilisation[0] + std::abs(g.y()) * s.unit_utilisation[1] +
          std::abs(g.z()) * s.unit_utilisation[2]) * (1.0 + kBoundSlack);
}

}  // namespace stewie::loads::envelope_internal
