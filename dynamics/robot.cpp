#include "dynamics/robot.h"

namespace stewie::dynamics {
namespace {
struct JointNames {
  std::string name[kNumJoints], parent[kNumJoints], child[kNumJoints];
  JointNames() {
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const std::string l = "leg" + std::to_string(leg + 1);
      const int s = joint_id(leg, JointType::kServo), e = joint_id(leg, JointType::kElbow),
                b = joint_id(leg, JointType::kBall);
      name[s] = l + ".servo", parent[s] = "base", child[s] = l + ".crank";
      name[e] = l + ".elbow", parent[e] = l + ".crank", child[e] = l + ".rod";
      name[b] = l + ".ball", parent[b] = l + ".rod", child[b] = "plate";
    }
  }
};
const JointNames& names() {
  static const JointNames n;
  return n;
}
}  // namespace

double moving_mass_kg(const Robot& robot) {
  using geometry::body_mass_properties;
  return body_mass_properties(robot.plate).mass_kg +
         kNumLegs * (body_mass_properties(robot.crank).mass_kg +
                     body_mass_properties(robot.rod).mass_kg);
}

const std::string& joint_name(int id) { return names().name[id]; }
const char* joint_kind(int id) { return joint_type(id) == JointType::kBall ? "ball" : "revolute"; }
const std::string& joint_parent_name(int id) { return names().parent[id]; }
const std::string& joint_child_name(int id) { return names().child[id]; }

}  // namespace stewie::dynamics
