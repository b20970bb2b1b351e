#include "loads/clearance_sweep.h"

#include <algorithm>
#include <fmt/format.h>

namespace stewie::loads {

// One placed part: which mesh, on which body (leg = -1 for base and plate).
struct ClearanceChecker::Instance {
  std::string name;   // "leg2.rod.link2"
  std::string body;   // "rod"
  std::string part;   // "link2"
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
  std::vector<geometry::TriangleMesh> meshes;
  auto add_body = [&](const geometry::Body& body, const std::string& body_name, int legs) {
    for (const auto& part : body.parts) {
      const int mesh = static_cast<int>(meshes.size());
      meshes.push_back(geometry::tessellate(part.shape));
      for (int leg = 0; leg < std::max(legs, 1); ++leg) {
        Instance inst;
        inst.body = body_name;
        inst.part = part.name;
        inst.leg = legs > 0 ? leg : -1;
        inst.name = (legs > 0 ? robot.legs[leg].name + "." : std::string()) + body_name + "." + part.name;
        inst.mesh = mesh;
        inst.X_BodyPart = part.X_BS;
        instances_.push_back(inst);
      }
    }
  };
  add_body(robot.base, "base", 0);
  add_body(robot.plate, "plate", 0);
  add_body(robot.crank, "crank", dynamics::kNumLegs);
  add_body(robot.rod, "rod", dynamics::kNumLegs);
  model_ = std::make_unique<geometry::ClearanceModel>(std::move(meshes), kSampleSpacing_m);
  for (int i = 0; i < static_cast<int>(instances_.size()); ++i) {
    for (int j = i + 1; j < static_cast<int>(instances_.size()); ++j) {
      const Instance &a = instances_[i], &b = instances_[j];
      if (a.body == b.body && a.leg == b.leg) continue;  // parts of one rigid body
      if (a.body == "base" && b.body == "base") continue;
      if (ignored(robot.clearance_ignore, a.body, a.part, a.leg, b.body, b.part, b.leg)) continue;
      pairs_.push_back({i, j});
    }
  }
}

ClearanceChecker::~ClearanceChecker() = default;

ClearanceSweepResult ClearanceChecker::sweep(const ClearanceSweepCase& c) const {
  ClearanceSweepResult out;
  out.input = c;
  out.pairs = static_cast<int>(pairs_.size());
  out.min_clearance_m = std::numeric_limits<double>::infinity();
  for (int i = 0; i < c.roll_rad.steps; ++i) {
    for (int j = 0; j < c.pitch_rad.steps; ++j) {
      for (int k = 0; k < c.heave_m.steps; ++k) {
        const dynamics::KinematicsResult pose = kin_.inverse(c.roll_rad.at(i), c.pitch_rad.at(j), c.heave_m.at(k));
        if (!pose.ok) {
          ++out.poses_unreachable;
          continue;
        }
        ++out.poses_checked;
        const dynamics::BodyPoses bodies = kin_.body_poses(pose.config);
        auto X_B = [&](const Instance& inst) -> Eigen::Isometry3d {
          if (inst.body == "plate") return bodies.X_BP * inst.X_BodyPart;
          if (inst.body == "crank") return bodies.X_BC[inst.leg] * inst.X_BodyPart;
          if (inst.body == "rod") return bodies.X_BR[inst.leg] * inst.X_BodyPart;
          return inst.X_BodyPart;
        };
        // Closest candidates first, so the smallest clearance so far prunes the rest.
        std::vector<std::pair<double, const Pair*>> order;
        order.reserve(pairs_.size());
        for (const Pair& p : pairs_) {
          order.push_back({model_->lower_bound(instances_[p.a].mesh, X_B(instances_[p.a]), instances_[p.b].mesh,
                                               X_B(instances_[p.b])),
                           &p});
        }
        std::sort(order.begin(), order.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
        for (const auto& [lower, p] : order) {
          if (lower >= out.min_clearance_m) break;
          const Instance &a = instances_[p->a], &b = instances_[p->b];
          const geometry::ClearanceResult d = model_->distance(a.mesh, X_B(a), b.mesh, X_B(b), out.min_clearance_m);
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
    out.error = fmt::format("case '{}': no pose of the sweep is reachable ({} tried)", c.name, out.poses_unreachable);
    return out;
  }
  out.ok = true;
  out.pass = !out.interference && out.min_clearance_m >= c.allowable_m;
  return out;
}

}  // namespace stewie::loads
