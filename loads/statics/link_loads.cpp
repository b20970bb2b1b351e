#include "loads/statics/link_loads.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "geometry/units.h"

namespace stewie::loads {
namespace {
using Eigen::Vector3d;
using dynamics::JointType;

using units::kPi;

// A section is treated as round (bending about its resultant axis, torsion at its radius)
// when its two second moments and fibre distances agree.
bool is_round(const geometry::Section& s) {
  return std::abs(s.Iy_m4 - s.Iz_m4) <= 1e-9 * s.Iy_m4 && std::abs(s.cy_m - s.cz_m) <= 1e-9 * s.cy_m;
}

double von_mises_Pa(const geometry::Section& s, double axial_N, double torsion_Nm, double My_Nm, double Mz_Nm) {
  double sigma = std::abs(axial_N) / s.area_m2, tau = 0.0;
  if (is_round(s)) {
    sigma += std::hypot(My_Nm, Mz_Nm) * s.cy_m / s.Iy_m4;
    tau = std::abs(torsion_Nm) * s.cy_m / s.J_m4;
  } else {
    sigma += std::abs(My_Nm) * s.cz_m / s.Iy_m4 + std::abs(Mz_Nm) * s.cy_m / s.Iz_m4;
    // A rectangle's largest torsional shear is at the middle of its long side: T t / J with t its
    // thickness, within 10 % (high) of Roark's exact value for the aspect ratios of links.
    tau = std::abs(torsion_Nm) * 2.0 * std::min(s.cy_m, s.cz_m) / s.J_m4;
  }
  return std::sqrt(sigma * sigma + 3.0 * tau * tau);
}

double margin(double allowable, double factor, double applied) {
  return applied > 0.0 ? allowable / (factor * applied) - 1.0 : std::numeric_limits<double>::infinity();
}

const dynamics::JointReaction& find(const std::vector<dynamics::JointReaction>& joints, int id) {
  for (const auto& j : joints)
    if (j.id == id) return j;
  throw std::invalid_argument("link_loads: the joint reactions are incomplete");
}

// One link between its parent joint (at p0) and child joint (at p1), in a frame X_BL whose x
// runs from p0 toward p1. `child` is the reaction at the child joint on the NEXT body (what
// this link exerts on it), so the load on this link there is its negative.
struct LinkInput {
  std::string name;
  Eigen::Isometry3d X_BL;
  Vector3d p0, p1;
  const dynamics::JointReaction* child;
  double mass_kg;
  Vector3d p_com_B;
  const std::optional<dynamics::LinkBeam>* beam;
  bool rod;
};

LinkResult solve_link(const LinkInput& in, const Vector3d& gravity_B, const StrengthFactors& f, int n_sections) {
  LinkResult r;
  r.name = in.name;
  r.length_m = (in.p1 - in.p0).norm();
  const Eigen::Matrix3d R = in.X_BL.linear();  // columns: the link's x, y, z in B
  const Vector3d x = R.col(0);
  const double s_com = (in.p_com_B - in.p0).dot(x);
  const Vector3d weight_N = in.mass_kg * gravity_B;
  r.has_section = in.beam->has_value();
  double compression_N = 0.0;
  // Evenly spaced sections, and the centre of mass: the load diagrams are straight between
  // the joints and the lumped weight, and every stress measure is convex in them, so the
  // largest stress of the link is at one of these sections (exact, not sampled).
  // At the centre of mass the shear steps by the weight: both sides of it are stations.
  struct Station {
    double s;
    bool weight_beyond;
  };
  std::vector<Station> stations;
  for (int k = 0; k < n_sections; ++k) {
    const double s = r.length_m * k / (n_sections - 1);
    stations.push_back({s, k == 0 || s_com > s});
  }
  if (s_com > 0.0 && s_com < r.length_m) {
    stations.push_back({s_com, true});
    stations.push_back({s_com, false});
  }
  std::stable_sort(stations.begin(), stations.end(), [](const Station& a, const Station& b) { return a.s < b.s; });
  for (const Station& st : stations) {
    const double s = st.s;
    const Vector3d c = in.p0 + s * x;
    // Everything beyond the cut: the next body's pull at the child joint, and the link's own
    // weight when its centre of mass lies beyond (at the parent end the whole of it).
    Vector3d F = -in.child->force_B_N;
    Vector3d M = -in.child->moment_B_Nm + (in.child->p_BJ_B - c).cross(-in.child->force_B_N);
    if (st.weight_beyond) {
      F += weight_N;
      M += (in.p_com_B - c).cross(weight_N);
    }
    const Vector3d F_L = R.transpose() * F, M_L = R.transpose() * M;
    LinkSection sec;
    sec.s_m = s;
    sec.axial_N = F_L.x();
    sec.shear_N = {F_L.y(), F_L.z()};
    sec.torsion_Nm = M_L.x();
    sec.bending_Nm = {M_L.y(), M_L.z()};
    if (r.has_section) {
      sec.von_mises_Pa = von_mises_Pa((*in.beam)->section, sec.axial_N, sec.torsion_Nm, sec.bending_Nm[0], sec.bending_Nm[1]);
      r.max_von_mises_Pa = std::max(r.max_von_mises_Pa, sec.von_mises_Pa);
    }
    compression_N = std::max(compression_N, -sec.axial_N);
    r.sections.push_back(sec);
  }
  if (r.has_section) {
    const dynamics::LinkBeam& b = **in.beam;
    r.yield_Pa = b.yield_Pa;
    r.ultimate_Pa = b.ultimate_Pa;
    r.margin_yield = margin(b.yield_Pa, f.yield, r.max_von_mises_Pa);
    r.margin_ultimate = margin(b.ultimate_Pa, f.ultimate, r.max_von_mises_Pa);
    if (in.rod) {
      // Pinned at the elbow and at the ball, about the weaker axis: Euler or Johnson.
      Buckling bk = column_buckling(b.section, b.youngs_Pa, b.yield_Pa, r.length_m);
      bk.compression_N = compression_N;
      bk.margin = margin(bk.critical_N, f.ultimate, compression_N);
      r.buckling = bk;
    }
  }
  return r;
}

}  // namespace

Buckling column_buckling(const geometry::Section& section, double youngs_Pa, double yield_Pa, double length_m) {
  const double I_min = std::min(section.Iy_m4, section.Iz_m4);
  if (!(section.area_m2 > 0.0 && I_min > 0.0 && youngs_Pa > 0.0 && yield_Pa > 0.0 && length_m > 0.0)) {
    throw std::invalid_argument("column_buckling: the area, second moments, E, yield and length must be positive");
  }
  Buckling b;
  b.slenderness = length_m / std::sqrt(I_min / section.area_m2);
  b.transition_slenderness = std::sqrt(2.0 * kPi * kPi * youngs_Pa / yield_Pa);
  if (b.slenderness >= b.transition_slenderness) {
    b.formula = "euler";
    b.critical_N = kPi * kPi * youngs_Pa * I_min / (length_m * length_m);
  } else {
    b.formula = "johnson";
    b.critical_N = section.area_m2 * (yield_Pa - yield_Pa * yield_Pa * b.slenderness * b.slenderness / (4.0 * kPi * kPi * youngs_Pa));
  }
  return b;
}

LinkModel::LinkModel(const dynamics::Kinematics& kin)
    : kin_(kin), crank_(geometry::body_mass_properties(kin.robot().crank)), rod_(geometry::body_mass_properties(kin.robot().rod)) {}

std::vector<LinkResult> LinkModel::loads(const dynamics::Configuration& config, const std::vector<dynamics::JointReaction>& joints,
                                         const Eigen::Vector3d& gravity_B_mps2, const StrengthFactors& factors,
                                         int sections_per_link) const {
  const dynamics::Robot& robot = kin_.robot();
  const dynamics::BodyPoses poses = kin_.body_poses(config);
  std::vector<LinkResult> out;
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    const auto& servo = find(joints, dynamics::joint_id(i, JointType::kServo));
    const auto& elbow = find(joints, dynamics::joint_id(i, JointType::kElbow));
    const auto& ball = find(joints, dynamics::joint_id(i, JointType::kBall));
    const std::string leg = robot.legs[i].name;
    out.push_back(solve_link({leg + ".crank", poses.X_BC[i], servo.p_BJ_B, elbow.p_BJ_B, &elbow, crank_.mass_kg,
                              poses.X_BC[i] * crank_.p_BoBcm_B, &robot.structure.crank, false},
                             gravity_B_mps2, factors, sections_per_link));
    out.push_back(solve_link({leg + ".rod", poses.X_BR[i], elbow.p_BJ_B, ball.p_BJ_B, &ball, rod_.mass_kg,
                              poses.X_BR[i] * rod_.p_BoBcm_B, &robot.structure.rod, true},
                             gravity_B_mps2, factors, sections_per_link));
  }
  return out;
}

LinkStressSummary LinkModel::stress_summary(const dynamics::Configuration& config, const std::vector<dynamics::JointReaction>& joints,
                                            const Eigen::Vector3d& gravity_B_mps2, const StrengthFactors& factors) const {
  LinkStressSummary s;
  s.worst_margin_yield = std::numeric_limits<double>::infinity();
  // The largest stress is at an end or at the centre of mass (loads()' stations): two
  // sections and the centre of mass are enough.
  for (const LinkResult& r : loads(config, joints, gravity_B_mps2, factors, 2)) {
    if (!r.has_section) continue;
    s.max_von_mises_Pa = std::max(s.max_von_mises_Pa, r.max_von_mises_Pa);
    if (r.margin_yield < s.worst_margin_yield) {
      s.worst_margin_yield = r.margin_yield;
      s.link = r.name;
    }
  }
  return s;
}

std::vector<LinkResult> link_loads(const dynamics::Robot& robot, const dynamics::Configuration& config,
                                   const std::vector<dynamics::JointReaction>& joints, const Eigen::Vector3d& gravity_B_mps2,
                                   const StrengthFactors& factors, int sections_per_link) {
  const dynamics::Kinematics kin(robot);
  return LinkModel(kin).loads(config, joints, gravity_B_mps2, factors, sections_per_link);
}

std::vector<ShaftResult> servo_shafts(const dynamics::Robot& robot, const std::vector<dynamics::JointReaction>& joints,
                                      const StrengthFactors& factors) {
  std::vector<ShaftResult> out;
  if (!robot.servo_shaft) return out;
  const dynamics::ServoShaft& sh = *robot.servo_shaft;
  const double d3 = sh.diameter_m * sh.diameter_m * sh.diameter_m;
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    const auto& j = find(joints, dynamics::joint_id(i, JointType::kServo));
    const Vector3d a = j.axis_B.normalized();
    ShaftResult r;
    r.name = robot.legs[i].name + ".servo_shaft";
    r.torsion_Nm = j.moment_B_Nm.dot(a);
    // The reaction the shaft gives the crank, moved to the bearing, a lever behind or ahead of
    // the crank along the axis.
    for (double side : {-1.0, 1.0}) {
      const Vector3d p_bearing = j.p_BJ_B + side * sh.bearing_to_horn_m * a;
      const Vector3d M = j.moment_B_Nm + (j.p_BJ_B - p_bearing).cross(j.force_B_N);
      r.bending_Nm = std::max(r.bending_Nm, (M - M.dot(a) * a).norm());
    }
    const double sigma = 32.0 * r.bending_Nm / (kPi * d3), tau = 16.0 * std::abs(r.torsion_Nm) / (kPi * d3);
    r.von_mises_Pa = std::sqrt(sigma * sigma + 3.0 * tau * tau);
    r.margin_yield = margin(sh.yield_Pa, factors.yield, r.von_mises_Pa);
    r.margin_ultimate = margin(sh.ultimate_Pa, factors.ultimate, r.von_mises_Pa);
    out.push_back(r);
  }
  return out;
}

std::vector<JointCheck> joint_checks(const dynamics::Robot& robot, const std::vector<dynamics::JointReaction>& joints,
                                     const Eigen::Vector3d& plate_normal_B, const StrengthFactors& factors) {
  std::vector<JointCheck> out;
  const dynamics::JointAllowables& a = robot.allowables;
  auto add = [&](const std::string& name, const char* check, double applied, double allowable) {
    if (allowable > 0.0) out.push_back({name, check, applied, allowable, margin(allowable, factors.ultimate, applied)});
  };
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    const auto& ball = find(joints, dynamics::joint_id(i, JointType::kBall));
    const auto& elbow = find(joints, dynamics::joint_id(i, JointType::kElbow));
    // The rod's force on the plate: pulling away from the plate's underside (against its
    // normal) draws the ball out of its socket.
    add(ball.name(), "pull-out", std::max(0.0, -ball.force_B_N.dot(plate_normal_B)), a.ball_pullout_N);
    add(ball.name(), "bearing", ball.force_B_N.norm(), a.ball_bearing_N);
    const Vector3d axis = elbow.axis_B.normalized();
    const Vector3d across = elbow.force_B_N - elbow.force_B_N.dot(axis) * axis;
    add(elbow.name(), "shear", across.norm(), a.elbow_shear_N);
    add(elbow.name(), "bearing", across.norm(), a.elbow_bearing_N);
  }
  return out;
}

LinkStressSummary link_stress_summary(const dynamics::Robot& robot, const dynamics::Configuration& config,
                                      const std::vector<dynamics::JointReaction>& joints, const Eigen::Vector3d& gravity_B_mps2,
                                      const StrengthFactors& factors) {
  const dynamics::Kinematics kin(robot);
  return LinkModel(kin).stress_summary(config, joints, gravity_B_mps2, factors);
}

}  // namespace stewie::loads
