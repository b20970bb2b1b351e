#include "loads/statics/clearance_sweep.h"
#include "loads/archive.h"

#include <algorithm>
#include <map>
#include <fmt/format.h>

#include "geometry/units.h"

namespace stewie::loads {

// One placed part: which mesh, on which body (leg = -1 for base and plate).
struct ClearanceChecker::Instance {
  std::string name;   // "leg2.rod.link2"
  std::string body;   // "rod"
  std::string part;   // "link2"
  dynamics::BodyKind kind;
  int leg = -1;
  int mesh = 0;
  Eigen::Isometry3d X_BodyPart;
};

struct ClearanceChecker::Pair {
  int a, b;
};

namespace {
bool matches(const std::string& pattern, const std::string& body, const std::string& part) {
  return pattern == body || pattern == body + "." + part;
}
// "a/b" ignores instance pairs matching (a, b) either way; leg bodies pair only within a leg.
bool ignored(const std::vector<std::string>& rules, const std::string& b1, const std::string& p1, int leg1,
             const std::string& b2, const std::string& p2, int leg2) {
  for (const auto& r : rules) {
    const auto slash = r.find('/');
    const std::string x = r.substr(0, slash), y = r.substr(slash + 1);
    const bool hit = (matches(x, b1, p1) && matches(y, b2, p2)) || (matches(x, b2, p2) && matches(y, b1, p1));
    if (hit && (leg1 < 0 || leg2 < 0 || leg1 == leg2)) return true;
  }
  return false;
}
}  // namespace

ClearanceChecker::ClearanceChecker(const dynamics::Kinematics& kinematics) : kin_(kinematics) {
  const dynamics::Robot& robot = kin_.robot();
  // Every part once per placement; a part shared by the three legs has one mesh. With the
  // body poses at identity, place_parts gives each part's pose in its own body frame.
  dynamics::BodyPoses identity;
  for (int i = 0; i < dynamics::kNumLegs; ++i) identity.X_BC[i] = identity.X_BR[i] = Eigen::Isometry3d::Identity();
  identity.X_BP = Eigen::Isometry3d::Identity();
  std::vector<geometry::TriangleMesh> meshes;
  std::map<const geometry::Part*, int> mesh_of;
  for (const dynamics::PlacedPart& placed : dynamics::place_parts(robot, identity)) {
    auto [it, added] = mesh_of.emplace(placed.part, static_cast<int>(meshes.size()));
    if (added) meshes.push_back(geometry::tessellate(placed.part->shape));
    Instance inst;
    inst.name = placed.name;
    inst.kind = placed.body;
    inst.body = placed.owner->name;
    inst.part = placed.part->name;
    inst.leg = placed.leg;
    inst.mesh = it->second;
    inst.X_BodyPart = placed.X_BS;
    instances_.push_back(inst);
  }
  model_ = std::make_unique<geometry::ClearanceModel>(std::move(meshes), kSampleSpacing_m);
  for (int i = 0; i < static_cast<int>(instances_.size()); ++i) {
    for (int j = i + 1; j < static_cast<int>(instances_.size()); ++j) {
      const Instance &a = instances_[i], &b = instances_[j];
      if (a.kind == b.kind && a.leg == b.leg) continue;  // parts of one rigid body
      if (ignored(robot.clearance_ignore, a.body, a.part, a.leg, b.body, b.part, b.leg)) continue;
      pairs_.push_back({i, j});
    }
  }
}

ClearanceChecker::~ClearanceChecker() = default;

std::optional<SizeEstimate> ClearanceSweepAnalysis::estimate(const dynamics::Plant&, int) const {
  SizeEstimate e;
  e.cases = static_cast<double>(case_.roll_rad.steps) * case_.pitch_rad.steps * case_.heave_m.steps;
  e.grid = fmt::format("{} rolls x {} pitches x {} heaves", case_.roll_rad.steps, case_.pitch_rad.steps, case_.heave_m.steps);
  e.seconds = e.cases / kClearancePosesPerSecond;  // one core
  e.rate = fmt::format("{:.3g} poses/s, one core, tests/benchmarks", kClearancePosesPerSecond);
  e.memory_bytes = 1e6;  // per pose only the parts' placements: the meshes are the robot's
  return e;
}

ClearanceOutcome ClearanceChecker::sweep(const ClearanceSweepCase& c, Progress* progress) const {
  ClearanceOutcome out;
  out.name = c.name;
  out.type = ClearanceSweepAnalysis::kType;
  out.input = c;
  out.pairs = static_cast<int>(pairs_.size());
  out.min_clearance_m = std::numeric_limits<double>::infinity();
  std::vector<Eigen::Isometry3d> X_B(instances_.size());
  std::vector<std::pair<double, const Pair*>> order;
  order.reserve(pairs_.size());
  for (int i = 0; i < c.roll_rad.steps; ++i) {
    if (progress) progress->update(static_cast<double>(i) / c.roll_rad.steps);
    for (int j = 0; j < c.pitch_rad.steps; ++j) {
      for (int k = 0; k < c.heave_m.steps; ++k) {
        const dynamics::KinematicsResult pose = kin_.inverse(c.roll_rad.at(i), c.pitch_rad.at(j), c.heave_m.at(k));
        if (!pose.ok) {
          ++out.poses_unreachable;
          continue;
        }
        ++out.poses_checked;
        // Each part's pose at this configuration, once.
        const dynamics::BodyPoses bodies = kin_.body_poses(pose.config);
        for (std::size_t n = 0; n < instances_.size(); ++n)
          X_B[n] = bodies.of(instances_[n].kind, instances_[n].leg) * instances_[n].X_BodyPart;
        // Closest candidates first, so the smallest clearance so far prunes the rest.
        order.clear();
        for (const Pair& p : pairs_) {
          order.push_back({model_->lower_bound(instances_[p.a].mesh, X_B[p.a], instances_[p.b].mesh, X_B[p.b]), &p});
        }
        std::sort(order.begin(), order.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
        for (const auto& [lower, p] : order) {
          if (lower >= out.min_clearance_m) break;
          const Instance &a = instances_[p->a], &b = instances_[p->b];
          const geometry::ClearanceResult d = model_->distance(a.mesh, X_B[p->a], b.mesh, X_B[p->b], out.min_clearance_m);
          if (d.distance_m < out.min_clearance_m) {
            out.min_clearance_m = d.distance_m;
            out.part_a = a.name;
            out.part_b = b.name;
            out.worst = pose.config;
            out.worst_rpy_rad = dynamics::rpy_from_rotation(pose.config.plate.R_BP);
            out.worst_heave_m = c.heave_m.at(k);
            out.point_B = d.point_W;
            out.interference = out.interference || d.intersecting;
          }
          if (out.interference) break;  // nothing is smaller than an interference
        }
      }
    }
  }
  if (out.poses_checked == 0) {
    out.verdict = Verdict::kError;
    out.error = fmt::format("case '{}': no pose of the sweep is reachable ({} tried)", c.name, out.poses_unreachable);
    out.headline = out.error;
    return out;
  }
  const bool pass = !out.interference && out.min_clearance_m >= c.allowable_m;
  out.verdict = pass ? Verdict::kPass : Verdict::kFail;
  out.margin = c.allowable_m > 0.0 ? out.min_clearance_m / c.allowable_m - 1.0
                                   : (out.interference ? -1.0 : std::numeric_limits<double>::infinity());
  out.governing.consider("clearance", out.part_a + "/" + out.part_b, out.margin);
  out.headline = fmt::format("min clearance {:.3f} mm ({} / {}) over {} poses", units::m_to_mm(out.min_clearance_m), out.part_a,
                             out.part_b, out.poses_checked);
  return out;
}

// The results another process gets (loads/archive.h).
STEWIE_OUTCOME_FIELDS(ClearanceOutcome, x.poses_checked, x.poses_unreachable, x.pairs, x.min_clearance_m, x.part_a, x.part_b, x.worst, x.worst_rpy_rad, x.worst_heave_m, x.point_B, x.interference, x.margin)

}  // namespace stewie::loads
