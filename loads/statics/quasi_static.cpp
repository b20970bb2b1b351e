#include "loads/statics/quasi_static.h"
#include "loads/archive.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "geometry/units.h"

namespace stewie::loads {
namespace {
using dynamics::JointType;

// Loop closure from the kinematics is at round-off (~1e-15 m); 1e-9 m flags a real failure.
constexpr double kMaxConstraintError_m = 1e-9;
}  // namespace

// Sizing (Outcome::sizing). At a fixed pose the statics are linear in the loads, so every
// joint reaction is affine in the mass m of the case's payload body (its centre of mass kept,
// its inertia scaled with m: the same body, denser or lighter): J(m) = J0 + m (J1 - J0), from
// two solves (m = 0 and 1 kg, the case's other loads kept). A payload above the plate under a
// lateral load factor puts its moment, m g h, on the plate, as it does in evaluate(). Every
// margin then follows from J(m). The servo torques are affine in m, and so is the rated capacity's applied load
// along the plate normal: their limits are solved in closed form,
//   fos |a + b m| <= allowable  ->  m <= (allowable / fos - sign(b) a) / |b|.
// A link's, shaft's or joint's utilisation (factor x applied / allowable) is a norm of affine
// loads, so convex in m: if it is below 1 at m = 0 it crosses 1 once, and that crossing is
// solved by bisection to 1e-12 kg.
namespace {
Sizing size(const dynamics::Plant& plant, const LinkModel& link_model, const QuasiStaticOutcome& out, const QuasiStaticCase& c,
            const dynamics::StaticSolution& sol) {
  const dynamics::Robot& robot = plant.robot();
  const double fos = c.factor_of_safety;
  Sizing s;
  double worst = 0.0;
  for (int i = 0; i < dynamics::kNumLegs; ++i) worst = std::max(worst, std::abs(sol.servo_torque_Nm[i]));
  s.servo_torque_needed_Nm = fos * worst;

  auto solve_with = [&](double m_kg) {
    dynamics::StaticLoad load;
    load.gravity_B_mps2 = c.gravity_B_mps2;
    load.plate_force_B_N = c.plate_force_B_N;
    load.payload = scaled_payload(c.payload, m_kg);
    return plant.simbody().solve_static(out.config, load);
  };
  const dynamics::StaticSolution s0 = solve_with(0.0), s1 = solve_with(1.0);
  const Eigen::Vector3d a = s0.servo_torque_Nm, b = s1.servo_torque_Nm - s0.servo_torque_Nm;
  auto joints_at = [&](double m) {
    std::vector<dynamics::JointReaction> j(s0.joints.begin(), s0.joints.end());
    for (std::size_t k = 0; k < j.size(); ++k) {
      j[k].force_B_N += m * (s1.joints[k].force_B_N - s0.joints[k].force_B_N);
      j[k].moment_B_Nm += m * (s1.joints[k].moment_B_Nm - s0.joints[k].moment_B_Nm);
    }
    return j;
  };
  const Eigen::Vector3d n = out.config.plate.R_BP.col(2);
  auto on_plate_normal = [&](const std::vector<dynamics::JointReaction>& j) {
    double f = 0.0;
    for (const auto& r : j)
      if (dynamics::joint_type(r.id) == JointType::kBall) f += r.force_B_N.dot(n);
    return f;
  };
  // The rated capacity, when the robot has one (no rating: no capacity limit).
  const double cap_factor = robot.capacity_includes_factor_of_safety ? 1.0 : fos;
  const bool rated = robot.capacity_N.has_value();
  const bool per_leg = rated && robot.capacity_basis == dynamics::Robot::CapacityBasis::kPerLeg;
  // The largest utilisation of the elements that are not affine in m, and which it is.
  auto other_utilisation = [&](double m, std::string* which) {
    const auto j = joints_at(m);
    double u = 0.0;
    auto take = [&](double x, const std::string& w) {
      if (x > u) u = x, *which = w;
    };
    for (const LinkResult& L : link_model.loads(out.config, j, c.gravity_B_mps2, c.strength, 2)) {
      if (per_leg && L.name.find(".rod") != std::string::npos) {
        double axial = 0.0;
        for (const auto& sec : L.sections) axial = std::max(axial, std::abs(sec.axial_N));
        take(cap_factor * axial / *robot.capacity_N, "capacity (" + L.name + " axial)");
      }
      if (!L.has_section) continue;
      take(std::max(c.strength.yield * L.max_von_mises_Pa / L.yield_Pa, c.strength.ultimate * L.max_von_mises_Pa / L.ultimate_Pa),
           L.name);
      if (L.buckling) take(c.strength.ultimate * L.buckling->compression_N / L.buckling->critical_N, L.name + " buckling");
    }
    if (robot.servo_shaft) {
      for (const ShaftResult& sh : servo_shafts(robot, j, c.strength)) {
        take(std::max(c.strength.yield * sh.von_mises_Pa / robot.servo_shaft->yield_Pa,
                      c.strength.ultimate * sh.von_mises_Pa / robot.servo_shaft->ultimate_Pa),
             sh.name);
      }
    }
    for (const JointCheck& jc : joint_checks(robot, j, n, c.strength))
      take(c.strength.ultimate * jc.applied_N / jc.allowable_N, jc.name + " " + jc.check);
    return u;
  };

  double m_max = std::numeric_limits<double>::infinity();
  std::string by = "nothing (the payload loads no element)";
  auto affine_limit = [&](double a0, double b0, double allowable, const std::string& what) {
    if (std::abs(a0) > allowable) return false;
    if (std::abs(b0) > 1e-15) {
      const double m = (allowable - (b0 > 0 ? a0 : -a0)) / std::abs(b0);
      if (m < m_max) m_max = m, by = what;
    }
    return true;
  };
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    if (!affine_limit(a[i], b[i], robot.servo.allowable_torque_Nm() / fos, "servo " + robot.legs[i].name)) {
      s.max_payload_limited_by = "servo " + robot.legs[i].name + " fails with no payload";
      return s;
    }
  }
  if (rated && !per_leg) {
    const double f0 = on_plate_normal(joints_at(0.0)), f1 = on_plate_normal(joints_at(1.0));
    if (!affine_limit(f0, f1 - f0, *robot.capacity_N / cap_factor, "capacity")) {
      s.max_payload_limited_by = "capacity fails with no payload";
      return s;
    }
  }
  std::string which;
  if (other_utilisation(0.0, &which) > 1.0) {
    s.max_payload_limited_by = which + " fails with no payload";
    return s;
  }
  // The other elements: if one crosses before m_max, bisect for its crossing (convex: unique).
  double hi = std::isfinite(m_max) ? m_max : 1e3;
  if (other_utilisation(hi, &which) > 1.0) {
    double lo = 0.0;
    while (hi - lo > 1e-12 * std::max(1.0, hi)) {
      const double mid = 0.5 * (lo + hi);
      (other_utilisation(mid, &which) > 1.0 ? hi : lo) = mid;
    }
    other_utilisation(hi, &which);
    m_max = lo;
    by = which;
  }
  if (std::isfinite(m_max)) s.max_payload_kg = m_max;
  s.max_payload_limited_by = by;
  return s;
}
}  // namespace

dynamics::Payload scaled_payload(const dynamics::Payload& body, double mass_kg) {
  if (mass_kg <= 0.0) return dynamics::Payload::point(0.0);  // no mass: no payload body in the system
  dynamics::Payload p = body;
  p.mass_kg = mass_kg;
  p.I_Q_P = body.mass_kg > 0.0 ? Eigen::Matrix3d(body.I_Q_P * (mass_kg / body.mass_kg)) : Eigen::Matrix3d::Zero();
  return p;
}

dynamics::KinematicsResult resolve_pose(const dynamics::Kinematics& kin, const PoseSpec& pose) {
  if (pose.kind == PoseSpec::Kind::kServoAngles) return kin.forward(pose.servo_rad);
  return kin.inverse(pose.roll_rad, pose.pitch_rad, pose.heave_m);
}

const ServoMargin& QuasiStaticOutcome::weakest_servo() const {
  return *std::min_element(servos.begin(), servos.end(), [](const auto& a, const auto& b) { return a.margin < b.margin; });
}

const dynamics::JointReaction& QuasiStaticOutcome::most_loaded_joint() const {
  return *std::max_element(joints.begin(), joints.end(),
                           [](const auto& a, const auto& b) { return a.force_B_N.norm() < b.force_B_N.norm(); });
}

QuasiStaticOutcome evaluate(const dynamics::Plant& plant, const QuasiStaticCase& c) {
  QuasiStaticOutcome out;
  out.robot = &plant.robot();
  out.name = c.name;
  out.type = QuasiStaticAnalysis::kType;
  out.input = c;
  const dynamics::Robot& robot = plant.robot();
  const dynamics::Kinematics& kin = plant.kinematics();
  auto error = [&](const std::string& why) {
    out.verdict = Verdict::kError;
    out.error = fmt::format("case '{}': {}", c.name, why);
    out.headline = out.error;
    return out;
  };

  const dynamics::KinematicsResult pose = resolve_pose(kin, c.pose);
  if (!pose.ok) return error(pose.error);
  out.config = pose.config;
  auto singular = [&]() {
    out.checks.locked_conditioning = kin.locked_conditioning(out.config);
    return out.checks.locked_conditioning < kSingularConditioning;
  };
  const char* kSingular =
      "the pose is singular (conditioning {:.2e}): with the servos held the plate is not fixed, so the reactions are "
      "unbounded";
  if (singular()) return error(fmt::format(kSingular, out.checks.locked_conditioning));

  // Compliant: the servos hold the pose's angles as commands, and the plate sags.
  std::optional<dynamics::EquilibriumResult> eq;
  if (c.compliant) {
    eq = dynamics::solve_compliant_equilibrium(kin, dynamics::MovingMasses::of(robot, c.payload), pose.config.servo_rad,
                                               c.gravity_B_mps2, c.plate_force_B_N);
    CompliantResult& cr = out.compliant.emplace();
    cr.equilibrium = eq->ok;
    cr.reason = eq->why;
    cr.commanded = pose.config;
    cr.iterations = eq->iterations;
    if (eq->ok || eq->back_driven) {
      cr.sag_m = pose.config.plate.p_BP_B.z() - eq->config.plate.p_BP_B.z();
      const double c_n = pose.config.plate.R_BP.col(2).dot(eq->config.plate.R_BP.col(2));
      cr.tilt_change_rad = std::acos(std::clamp(c_n, -1.0, 1.0));
    }
    if (eq->back_driven) cr.back_driven_rest = eq->config;
    if (eq->ok) {
      out.config = eq->config;
      if (singular()) return error(fmt::format(kSingular, out.checks.locked_conditioning));
    }
    // With no equilibrium the rigid answer at the commanded pose still shows what the servos
    // would have to hold, and their failing margins.
  }
  out.plate_rpy_rad = dynamics::rpy_from_rotation(out.config.plate.R_BP);

  dynamics::StaticLoad load;
  load.gravity_B_mps2 = c.gravity_B_mps2;
  load.plate_force_B_N = c.plate_force_B_N;
  load.payload = c.payload;
  const dynamics::StaticSolution sol = plant.simbody().solve_static(out.config, load);
  out.checks.constraint_error_m = sol.constraint_error_m;
  out.checks.plate_free_reaction_N = sol.plate_free_reaction.tail<3>().norm();
  if (sol.constraint_error_m > kMaxConstraintError_m) {
    return error(fmt::format("the mechanism does not close at this pose (loop error {:.3e} m)", sol.constraint_error_m));
  }
  for (const auto& j : sol.joints) {
    if (!j.force_B_N.allFinite() || !j.moment_B_Nm.allFinite()) return error("the static solution is not finite: the pose is singular");
  }
  out.joints.assign(sol.joints.begin(), sol.joints.end());

  // Equilibrium of the whole mechanism: the base (through the three servo joints) carries the
  // weight of every moving body, the payload and the plate force.
  const double m_moving = dynamics::moving_mass_kg(robot);
  const Eigen::Vector3d external = (m_moving + c.payload.mass_kg) * c.gravity_B_mps2 + c.plate_force_B_N;
  Eigen::Vector3d through_servos = Eigen::Vector3d::Zero();
  Eigen::Vector3d on_plate = Eigen::Vector3d::Zero();
  for (const auto& j : sol.joints) {
    const JointType t = dynamics::joint_type(j.id);
    if (t == JointType::kServo) through_servos += j.force_B_N;
    if (t == JointType::kBall) on_plate += j.force_B_N;
  }
  const double scale = std::max(external.norm(), 1e-12);
  out.checks.equilibrium_residual = (through_servos + external).norm() / scale;

  bool pass = !eq || eq->ok;
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    ServoMargin s;
    s.name = robot.legs[i].name;
    s.torque_Nm = sol.servo_torque_Nm[i];
    s.stall_torque_Nm = robot.servo.allowable_torque_Nm();
    s.margin = margin_of_safety(s.stall_torque_Nm, c.factor_of_safety, std::abs(s.torque_Nm));
    // At rest the rotor does not accelerate: the gears carry the motor's torque.
    set_gear_margin(&s, robot.servo.gear_strength_Nm, c.factor_of_safety, s.torque_Nm);
    if (eq && eq->ok) s.deflection_rad = out.config.servo_rad[i] - pose.config.servo_rad[i];
    pass = pass && s.margin >= 0.0 && s.gear_margin >= 0.0;
    out.governing.consider("servo", s.name, s.margin);
    out.governing.consider("gear", s.name, s.gear_margin);
    out.servos.push_back(s);
  }
  const LinkModel link_model(kin);
  out.sizing = size(plant, link_model, out, c, sol);
  // The links' internal loads and stresses (loads/statics/link_loads.h); a link without a beam section
  // in the robot file has loads but no stresses, and no margin.
  out.links = link_model.loads(out.config, out.joints, c.gravity_B_mps2, c.strength);
  for (const LinkResult& L : out.links) {
    if (!L.has_section) continue;
    out.governing.consider("link_yield", L.name, L.margin_yield);
    out.governing.consider("link_ultimate", L.name, L.margin_ultimate);
    pass = pass && L.margin_yield >= 0.0 && L.margin_ultimate >= 0.0;
    if (L.buckling) {
      out.governing.consider("buckling", L.name, L.buckling->margin);
      pass = pass && L.buckling->margin >= 0.0;
    }
  }
  out.servo_shafts = servo_shafts(robot, out.joints, c.strength);
  for (const ShaftResult& sh : out.servo_shafts) {
    out.governing.consider("servo_shaft", sh.name, std::min(sh.margin_yield, sh.margin_ultimate));
    pass = pass && sh.margin_yield >= 0.0 && sh.margin_ultimate >= 0.0;
  }
  out.joint_checks = joint_checks(robot, out.joints, out.config.plate.R_BP.col(2), c.strength);
  for (const JointCheck& jc : out.joint_checks) {
    out.governing.consider("joint_" + jc.check, jc.name, jc.margin);
    pass = pass && jc.margin >= 0.0;
  }
  if (eq && eq->ok) out.checks.compliant_residual_Nm = (sol.servo_torque_Nm - eq->servo_torque_Nm).cwiseAbs().maxCoeff();
  // The rated capacity, on its declared basis, with no second factor when it has one already.
  // A robot without a rating has no capacity check: the plate load is still reported.
  Capacity& cap = out.capacity;
  cap.rated = robot.capacity_N.has_value();
  cap.allowable_N = robot.capacity_N.value_or(0.0);
  cap.includes_factor_of_safety = cap.rated && robot.capacity_includes_factor_of_safety;
  const double cap_factor = cap.includes_factor_of_safety ? 1.0 : c.factor_of_safety;
  if (cap.rated && robot.capacity_basis == dynamics::Robot::CapacityBasis::kPerLeg) {
    cap.basis = "per_leg";
    for (const LinkResult& L : out.links) {
      if (L.name.find(".rod") == std::string::npos) continue;
      double axial = 0.0;
      for (const auto& sec : L.sections) axial = std::max(axial, std::abs(sec.axial_N));
      if (axial > cap.applied_N) cap.applied_N = axial, cap.applied_where = L.name + " axial";
    }
  } else {
    cap.basis = cap.rated ? "whole_robot" : "";
    const Eigen::Vector3d n = out.config.plate.R_BP.col(2);
    cap.applied_N = std::abs(on_plate.dot(n));
    cap.lateral_N = (on_plate - on_plate.dot(n) * n).norm();
    cap.applied_where = "plate, along its normal";
  }
  if (cap.rated) {
    cap.margin = margin_of_safety(cap.allowable_N, cap_factor, cap.applied_N);
    out.governing.consider("capacity", cap.basis == "per_leg" ? cap.applied_where : "plate", cap.margin);
    pass = pass && cap.margin >= 0.0;
  }
  // What the model itself supports: every element's load is proportional to the case's loads
  // at a fixed pose, so the plate load at which the first reaches its allowable is the plate
  // load times the smallest allowable / applied.
  double lambda = std::numeric_limits<double>::infinity();
  auto limit = [&](double allowable, double applied, const std::string& what) {
    if (applied > 0.0 && allowable / applied < lambda) lambda = allowable / applied, cap.limiting = what;
  };
  for (const ServoMargin& sm : out.servos) limit(sm.stall_torque_Nm, std::abs(sm.torque_Nm), "servo " + sm.name + " (stall)");
  for (const LinkResult& L : out.links) {
    if (!L.has_section) continue;
    limit(L.yield_Pa, L.max_von_mises_Pa, L.name + " (yield)");
    if (L.buckling) limit(L.buckling->critical_N, L.buckling->compression_N, L.name + " (buckling)");
  }
  if (robot.servo_shaft)
    for (const ShaftResult& sh : out.servo_shafts) limit(robot.servo_shaft->yield_Pa, sh.von_mises_Pa, sh.name + " (yield)");
  for (const JointCheck& jc : out.joint_checks) limit(jc.allowable_N, jc.applied_N, jc.name + " (" + jc.check + ")");
  cap.model_limited_N = std::isfinite(lambda) ? lambda * on_plate.norm() : std::numeric_limits<double>::infinity();
  out.verdict = pass ? Verdict::kPass : Verdict::kFail;
  if (eq && !eq->ok) {  // no equilibrium on the compliant servos: that check governs, and fails
    out.governing.check = "compliant_equilibrium";
    out.governing.name = "plate";
    out.governing.failures.push_back({"compliant_equilibrium", "plate", out.governing.margin});
  }
  const ServoMargin& w = out.weakest_servo();
  const bool other = out.governing.check != "servo" && out.governing.check != "capacity";
  out.headline = fmt::format("worst servo {} {:.4f} N m (margin {:+.2f}), plate load {:.2f} N ({}){}{}", w.name,
                             w.torque_Nm, w.margin, out.capacity.applied_N,
                             cap.rated ? fmt::format("margin {:+.2f}", cap.margin) : std::string("no rated capacity"),
                             other ? fmt::format(", governing {} {} {:+.2f}", out.governing.check, out.governing.name, out.governing.margin) : "",
                             eq ? (eq->ok ? fmt::format(", sag {:.3f} mm", units::m_to_mm(out.compliant->sag_m))
                                          : ", no compliant equilibrium: " + eq->why)
                                : "");
  return out;
}

std::unique_ptr<Outcome> QuasiStaticAnalysis::run(const RunContext& context) const {
  return std::make_unique<QuasiStaticOutcome>(evaluate(context.plant(), case_));
}

// The results another process gets (loads/archive.h).
STEWIE_OUTCOME_FIELDS(QuasiStaticOutcome, x.config, x.plate_rpy_rad, x.joints, x.servos, x.capacity, x.links, x.servo_shafts, x.joint_checks, x.checks, x.compliant)

}  // namespace stewie::loads
