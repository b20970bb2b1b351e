#include "loads/fe/fe_static.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "dynamics/plant.h"
#include "geometry/units.h"
#include "loads/fe/calculix.h"
#include "loads/fe/convergence.h"
#include "loads/margins.h"
#include "loads/transient/transient.h"

namespace stewie::loads {
namespace {

using fe::PartModel;

// The deformation without the rigid motion a 3-2-1 hold leaves in it: u less its least-squares
// translation and small rotation about the centroid.
std::vector<Eigen::Vector3d> deformation_only(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& u) {
  const std::size_t n = x.size();
  Eigen::Vector3d c = Eigen::Vector3d::Zero(), ub = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) c += x[i], ub += u[i];
  c /= static_cast<double>(n);
  ub /= static_cast<double>(n);
  // theta minimises sum |u_i - ub - theta x d_i|^2: (sum [d]x^T [d]x) theta = sum d_i x (u_i - ub).
  Eigen::Matrix3d T = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = x[i] - c;
    T += d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose();
    rhs += d.cross(u[i] - ub);
  }
  const Eigen::Vector3d theta = T.ldlt().solve(rhs);
  std::vector<Eigen::Vector3d> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = u[i] - ub - theta.cross(x[i] - c);
  return out;
}

struct Solved {
  PartModel model;
  fe::StaticSolution solution;
  std::vector<Eigen::Vector3d> deformation;
  std::vector<fe::SeatLoad> seat_loads;
  std::vector<std::string> fixed_seats;
  Eigen::Vector3d resultant = Eigen::Vector3d::Zero();
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  double largest = 0.0;
  int max_vm_node = 0, max_u_node = 0;
};

Solved solve_at(const dynamics::Robot& robot, const FeStaticCase& c, const fe::PartRef& ref, const fe::MeshSpec& spec,
                const fe::MechanismLoad& load) {
  Solved s;
  s.model = fe::build_part_model(robot, ref, spec, c.print_knockdown, c.cad_density);
  const PartModel& m = s.model;
  fe::Problem p;
  p.mesh = &m.mesh;
  p.material = {m.material.E_Pa, m.material.nu, m.material.rho_kgpm3};
  fe::MechanismLoad applied = load;
  if (c.supports == FeStaticCase::Supports::kPaper) {
    // The paper's Ansys set-up: the ball-joint seats held, so their reactions are not loads
    // (the supports carry them).
    s.fixed_seats = fe::hold_ball_seats(m, &p.supports);
    if (s.fixed_seats.empty()) {
      throw std::runtime_error(fmt::format("supports: paper holds the ball-joint seats, and {} has none "
                                           "(use supports: inertia_relief)",
                                           ref.label));
    }
    for (dynamics::JointReaction& r : applied.joints) {
      if (dynamics::joint_type(r.id) == dynamics::JointType::kBall) r.force_B_N.setZero(), r.moment_B_Nm.setZero();
    }
  } else {
    p.supports = fe::three_two_one(m.mesh);
  }
  std::vector<Eigen::Vector3d> nodal = fe::mechanism_nodal_loads(robot, m, applied, &s.seat_loads);
  s.seat_loads.erase(std::remove_if(s.seat_loads.begin(), s.seat_loads.end(),
                                    [](const fe::SeatLoad& l) {
                                      return l.force_S_N.squaredNorm() == 0 && l.moment_S_Nm.squaredNorm() == 0;
                                    }),
                     s.seat_loads.end());
  for (std::size_t i = 0; i < nodal.size(); ++i) {
    s.resultant += nodal[i];
    s.moment += m.mesh.nodes_S_m[i].cross(nodal[i]);
  }
  for (const auto& l : s.seat_loads) s.largest = std::max(s.largest, l.force_S_N.norm());
  s.largest = std::max(s.largest, m.material.mass_kg * load.gravity_B_mps2.norm());
  p.nodal_force_N = std::move(nodal);
  p.iterative = c.iterative_solver;
  s.solution = fe::solve_static(p);
  s.deformation = c.supports == FeStaticCase::Supports::kPaper ? s.solution.u_m
                                                                : deformation_only(m.mesh.nodes_S_m, s.solution.u_m);
  for (std::size_t i = 0; i < m.mesh.nodes_S_m.size(); ++i) {
    if (s.solution.von_mises_Pa[i] > s.solution.von_mises_Pa[s.max_vm_node]) s.max_vm_node = static_cast<int>(i);
    if (s.deformation[i].norm() > s.deformation[s.max_u_node].norm()) s.max_u_node = static_cast<int>(i);
  }
  return s;
}

}  // namespace

std::unique_ptr<Outcome> FeStaticAnalysis::run(const RunContext& context) const {
  auto out = make_blank_outcome<FeStaticOutcome>(case_, type());
  const dynamics::Robot& robot = context.plant().robot();
  auto fail = [&](const std::string& why) { return fe::failed(std::move(out), why); };
  std::string why;
  const auto ref = fe::find_part(robot, case_.part, &why);
  if (!ref) return fail("part: " + why);
  out->part_label = ref->label;

  // An envelope's worst case for this part: the largest force on any of its joints.
  QuasiStaticCase loads = case_.loads;
  if (case_.envelope) {
    const EnvelopeOutcome env = run_envelope(context.plant(), *case_.envelope, &context.progress());
    if (!env.ok()) return fail(fmt::format("the envelope {} has no answer: {}", case_.loads_from, env.error));
    const EnvelopeJoint* worst = nullptr;
    for (int id : fe::part_joint_ids(*ref)) {
      const EnvelopeJoint& j = env.joints.at(id);
      if (!worst || j.force_N > worst->force_N) worst = &j;
    }
    if (!worst || worst->at.index < 0) return fail("the envelope evaluated no case");
    const EnvelopePoint& at = worst->at;
    loads.name = case_.loads_from;
    loads.gravity_B_mps2 = at.gravity_B_mps2();
    loads.payload = case_.envelope->payload(at.payload);
    loads.pose = PoseSpec{};
    loads.pose.roll_rad = at.roll_rad;
    loads.pose.pitch_rad = at.pitch_rad;
    loads.pose.heave_m = at.heave_m;
    loads.strength = case_.envelope->strength;
    loads.factor_of_safety = case_.envelope->factor_of_safety;
    out->loads_note = fmt::format(
        "envelope {}'s worst force on the part's joints: {} {:.4g} N, at roll {:.3g} deg, pitch {:.3g} deg, heave {:.3g} mm, "
        "load factor {} g, payload {:.4g} kg (case {} of {})",
        case_.loads_from, worst->name, worst->force_N, units::rad_to_deg(at.roll_rad), units::rad_to_deg(at.pitch_rad),
        units::m_to_mm(at.heave_m), fmt::format("[{:.3g}, {:.3g}, {:.3g}]", at.load_factor_g.x(), at.load_factor_g.y(),
                                                 at.load_factor_g.z()),
        at.payload_kg, at.index, env.cases_total);
  } else {
    out->loads_note = case_.loads_from.empty() ? "the case's own loads" : "quasi-static case " + case_.loads_from;
  }

  fe::MechanismLoad load;
  std::vector<LinkResult> links;  // the beams' answer (quasi-static loads only)
  if (case_.transient) {
    // A transient: the instant of the largest force on any of the part's joints, with the
    // plant's whole state then (reactions with their moments, the bodies' motion).
    const std::vector<int> ids = fe::part_joint_ids(*ref);
    std::optional<dynamics::SimSample> peak;
    double peak_N = -1.0;
    int peak_joint = ids.front();
    const TransientOutcome tr = simulate(context.plant(), *case_.transient, &context.progress(), [&](const dynamics::SimSample& s) {
      for (int id : ids) {
        const double f = s.joints[id].force_B_N.norm();
        if (f > peak_N) peak_N = f, peak = s, peak_joint = id;
      }
    });
    if (!tr.ok() || !peak) return fail(fmt::format("the transient {} has no answer: {}", case_.loads_from, tr.error));
    const dynamics::SimSample& s = *peak;
    load.joints.assign(s.joints.begin(), s.joints.end());
    load.poses = context.plant().kinematics().body_poses(s.config);
    if (ref->body == dynamics::BodyKind::kPlate) {
      fe::set_rigid_body_field(s.base.f_B_mps2, s.base.w_B_radps, s.base.wdot_B_radps2, s.config.plate.p_BP_B, s.plate.v_BP_B,
                               s.plate.a_BP_B, s.plate.w_BP_B, s.plate.alpha_BP_B, &load);
      load.payload = case_.transient->payload;
      // The payload's own rotational inertia: -(I alpha + w x I w), its absolute rates.
      const Eigen::Matrix3d R_BP = s.config.plate.R_BP;
      const Eigen::Matrix3d I_B = R_BP * load.payload.I_Q_P * R_BP.transpose();
      const Eigen::Vector3d w_abs = s.plate.w_abs_B;
      const Eigen::Vector3d alpha_abs = s.base.wdot_B_radps2 + s.plate.alpha_BP_B + s.base.w_B_radps.cross(s.plate.w_BP_B);
      load.payload_moment_B_Nm = -(I_B * alpha_abs + w_abs.cross(I_B * w_abs));
    } else {
      // The crank turns about its servo axis. The rod's motion follows from its two ends: the
      // elbow rides on the crank, the ball on the plate, and the rod turns relative to the crank
      // about the elbow axis only, at a rate that makes the two ends' velocities (then
      // accelerations) agree.
      const dynamics::Leg& leg = robot.legs[ref->leg];
      const Eigen::Vector3d w_C = s.servo_rate_radps[ref->leg] * leg.axis_B;
      const Eigen::Vector3d alpha_C = s.servo_accel_radps2[ref->leg] * leg.axis_B;
      if (ref->body == dynamics::BodyKind::kCrank) {
        fe::set_rigid_body_field(s.base.f_B_mps2, s.base.w_B_radps, s.base.wdot_B_radps2, leg.p_BS_B, Eigen::Vector3d::Zero(),
                                 Eigen::Vector3d::Zero(), w_C, alpha_C, &load);
      } else {
        const Eigen::Isometry3d& X_BR = load.poses.X_BR[ref->leg];
        const Eigen::Vector3d E = X_BR.translation(), r_SE = E - leg.p_BS_B;
        const Eigen::Vector3d Q = X_BR * Eigen::Vector3d(robot.rod_length_m, 0, 0), r_PQ = Q - s.config.plate.p_BP_B;
        const Eigen::Vector3d e = X_BR.linear().col(2), d = Q - E;  // the elbow axis; elbow to ball
        const Eigen::Vector3d v_E = w_C.cross(r_SE), a_E = alpha_C.cross(r_SE) + w_C.cross(w_C.cross(r_SE));
        const Eigen::Vector3d v_Q = s.plate.v_BP_B + s.plate.w_BP_B.cross(r_PQ);
        const Eigen::Vector3d a_Q = s.plate.a_BP_B + s.plate.alpha_BP_B.cross(r_PQ) + s.plate.w_BP_B.cross(s.plate.w_BP_B.cross(r_PQ));
        const Eigen::Vector3d ed = e.cross(d);
        // w_R = w_C + lambda e:  lambda (e x d) = v_Q - v_E - w_C x d.
        const double lambda = ed.dot(v_Q - v_E - w_C.cross(d)) / ed.squaredNorm();
        const Eigen::Vector3d w_R = w_C + lambda * e;
        // alpha_R = alpha_C + mu e + w_C x lambda e (e turns with the crank):
        //   mu (e x d) = a_Q - a_E - (alpha_C + w_C x lambda e) x d - w_R x (w_R x d).
        const Eigen::Vector3d known = alpha_C + w_C.cross(lambda * e);
        const double mu = ed.dot(a_Q - a_E - known.cross(d) - w_R.cross(w_R.cross(d))) / ed.squaredNorm();
        fe::set_rigid_body_field(s.base.f_B_mps2, s.base.w_B_radps, s.base.wdot_B_radps2, E, v_E, a_E, w_R, known + mu * e,
                                 &load);
      }
    }
    out->loads_note = fmt::format("transient {} at {:.4g} s, the largest force on the part's joints: {} {:.4g} N",
                                  case_.loads_from, s.t_s, dynamics::joint_name(peak_joint), peak_N);
  } else {
    // The mechanism's answer for the loads: the joint reactions and the pose.
    const QuasiStaticOutcome qs = evaluate(context.plant(), loads);
    if (!qs.ok()) {
      return fail(fmt::format("the loads ({}) have no answer: {}",
                              case_.loads_from.empty() ? "this case's own" : "case " + case_.loads_from, qs.error));
    }
    load.joints = qs.joints;
    load.poses = context.plant().kinematics().body_poses(qs.config);
    load.gravity_B_mps2 = loads.gravity_B_mps2;
    load.payload = loads.payload;
    load.plate_force_B_N = loads.plate_force_B_N;
    links = qs.links;
  }

  try {
    context.progress().update(0.0);
    Solved s = solve_at(robot, case_, *ref, case_.mesh, load);
    const PartModel& m = s.model;
    out->mesh = fe::MeshInfo::of(m.mesh, case_.mesh);
    out->material = m.material;
    out->seat_loads = s.seat_loads;
    out->fixed_seats = s.fixed_seats;
    out->load_resultant_N = s.resultant;
    out->load_moment_resultant_Nm = s.moment;
    out->largest_load_N = s.largest;
    out->support_reaction_N = s.solution.support_reaction_N;
    out->max_von_mises_Pa = s.solution.von_mises_Pa[s.max_vm_node];
    out->max_von_mises_at = fe::locate(m, s.max_vm_node);
    out->max_displacement_m = s.deformation[s.max_u_node].norm();
    out->max_displacement_at = fe::locate(m, s.max_u_node);
    out->solve_seconds = s.solution.solve_seconds;
    const StrengthFactors& f = loads.strength;
    out->margin_yield = margin_of_safety(m.material.yield_Pa, f.yield, out->max_von_mises_Pa);
    out->margin_ultimate = margin_of_safety(m.material.ultimate_Pa, f.ultimate, out->max_von_mises_Pa);
    out->surface = fe::Surface::of(m.mesh);
    out->node_p_S_m = m.mesh.nodes_S_m;
    out->node_von_mises_Pa = s.solution.von_mises_Pa;
    out->node_displacement_m = s.deformation;

    // A link: the beam's answer beside the solid's.
    if (ref->body != dynamics::BodyKind::kPlate) {
      const std::string link = fmt::format("leg{}.{}", ref->leg + 1, ref->body == dynamics::BodyKind::kCrank ? "crank" : "rod");
      for (const LinkResult& l : links) {
        if (l.name == link && l.has_section) out->beam_von_mises_Pa = l.max_von_mises_Pa;
      }
    }
    out->governs = out->beam_von_mises_Pa > 0
                       ? fmt::format("The solid's peak, {:.3g} MPa at the {}, governs: the beam ({:.3g} MPa) knows no hole or "
                                     "fillet",
                                     units::Pa_to_MPa(out->max_von_mises_Pa), out->max_von_mises_at.feature,
                                     units::Pa_to_MPa(out->beam_von_mises_Pa))
                       : fmt::format("The solid's peak, {:.3g} MPa at the {}", units::Pa_to_MPa(out->max_von_mises_Pa),
                                     out->max_von_mises_at.feature);

    // Mesh convergence: the same case at 2 h and sqrt(2) h.
    if (case_.convergence) {
      for (double factor : {2.0, std::sqrt(2.0)}) {
        context.progress().update(factor == 2.0 ? 0.3 : 0.6);
        fe::MeshSpec coarse = case_.mesh;
        coarse.size_m *= factor;
        const Solved c = solve_at(robot, case_, *ref, coarse, load);
        out->convergence.push_back({coarse.size_m, static_cast<int>(c.model.mesh.tets.size()),
                                    c.solution.von_mises_Pa[c.max_vm_node], c.deformation[c.max_u_node].norm()});
      }
      out->convergence.push_back({case_.mesh.size_m, out->mesh.elements, out->max_von_mises_Pa, out->max_displacement_m});
      const auto& k = out->convergence;
      const fe::Richardson vm = fe::richardson({{{k[0].size_m, k[0].max_von_mises_Pa},
                                                 {k[1].size_m, k[1].max_von_mises_Pa},
                                                 {k[2].size_m, k[2].max_von_mises_Pa}}});
      const fe::Richardson u = fe::richardson({{{k[0].size_m, k[0].max_displacement_m},
                                                {k[1].size_m, k[1].max_displacement_m},
                                                {k[2].size_m, k[2].max_displacement_m}}});
      out->extrapolated_von_mises_Pa = vm.extrapolated;
      out->discretisation_error_von_mises = vm.gci_fine;
      out->extrapolated_displacement_m = u.extrapolated;
      out->discretisation_error_displacement = u.gci_fine;
      out->convergence_note = "Peak von Mises: " + vm.message + ". Largest deformation: " + u.message + ".";
    }
  } catch (const std::exception& e) {
    return fail(e.what());
  }

  out->governing.consider("fe_yield", out->part_label, out->margin_yield);
  out->governing.consider("fe_ultimate", out->part_label, out->margin_ultimate);
  out->verdict = out->governing.margin >= 0 ? Verdict::kPass : Verdict::kFail;
  out->headline = fmt::format("{}: {:.3g} MPa von Mises at the {} (margin {:+.2f} yield), {:.3g} mm deformation; {} nodes, "
                              "{} C3D10",
                              out->part_label, units::Pa_to_MPa(out->max_von_mises_Pa), out->max_von_mises_at.feature,
                              out->margin_yield, units::m_to_mm(out->max_displacement_m), out->mesh.nodes, out->mesh.elements);
  return out;
}

STEWIE_OUTCOME_FIELDS(FeStaticOutcome, x.part_label, x.loads_note, x.mesh, x.material, x.seat_loads, x.fixed_seats, x.load_resultant_N, x.load_moment_resultant_Nm,
                      x.largest_load_N, x.support_reaction_N, x.max_von_mises_Pa, x.max_von_mises_at,
                      x.max_displacement_m, x.max_displacement_at, x.margin_yield, x.margin_ultimate, x.beam_von_mises_Pa,
                      x.governs, x.convergence, x.extrapolated_von_mises_Pa, x.extrapolated_displacement_m,
                      x.discretisation_error_von_mises, x.discretisation_error_displacement, x.convergence_note, x.surface,
                      x.node_von_mises_Pa, x.node_displacement_m, x.node_p_S_m, x.solve_seconds)

}  // namespace stewie::loads
