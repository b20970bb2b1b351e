#include "loads/vibration/modal.h"
#include "loads/archive.h"

#include <fmt/format.h>

#include "geometry/units.h"

namespace stewie::loads {

std::vector<BodyShape> mode_shape(const dynamics::LinearModel& model, const Eigen::VectorXd& phi, double length_m) {
  std::vector<BodyShape> out;
  double largest = 0.0;
  for (const auto& b : model.bodies) {
    const Eigen::Matrix<double, 6, 1> d = b.map * phi;
    BodyShape s;
    s.body = b.name;
    s.rotation_rad = d.head<3>();
    s.translation_m = d.tail<3>();
    largest = std::max({largest, s.translation_m.norm(), s.rotation_rad.norm() * length_m});
    out.push_back(s);
  }
  const double scale = largest > 0 ? units::mm_to_m(1.0) / largest : 0.0;
  for (auto& s : out) s.translation_m *= scale, s.rotation_rad *= scale;
  return out;
}

ModalOutcome modal_analysis(const dynamics::Plant& plant, const ModalCase& c) {
  ModalOutcome out;
  out.name = c.name;
  out.type = ModalAnalysis::kType;
  out.input = c;
  const dynamics::LinearModel model = linearize_case(plant, c.base);
  if (!model.ok) {
    out.verdict = Verdict::kError;
    out.error = fmt::format("case '{}': {}", c.name, model.error);
    out.headline = out.error;
    return out;
  }
  out.equilibrium = model.equilibrium;
  for (const auto& b : model.bodies) out.body_origin_B.push_back(b.p_BO_B);
  // The skeleton and the placed parts at the equilibrium, with the body each moves with
  // (shape order: plate, then per leg crank and rod).
  const dynamics::Kinematics& kin = plant.kinematics();
  const dynamics::Configuration& q = model.equilibrium;
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    const Eigen::Vector3d S = plant.robot().legs[i].p_BS_B, E = kin.elbow_point_B(i, q.servo_rad[i]);
    const Eigen::Vector3d B = kin.ball_point_B(i, q.plate), B_next = kin.ball_point_B((i + 1) % 3, q.plate);
    out.skeleton.push_back({S, E, 1 + 2 * i});
    out.skeleton.push_back({E, B, 2 + 2 * i});
    out.skeleton.push_back({B, B_next, 0});
    out.skeleton.push_back({q.plate.p_BP_B, B, 0});
  }
  for (const dynamics::PlacedPart& pp : dynamics::place_parts(plant.robot(), kin.body_poses(q))) {
    ScenePart sp;
    sp.name = pp.name;
    if (const auto* m = std::get_if<geometry::MeshShape>(&pp.part->shape)) sp.mesh = m->mesh;
    else sp.mesh = std::make_shared<const geometry::TriangleMesh>(geometry::tessellate(pp.part->shape));
    sp.X_BS = pp.X_BS;
    sp.body = pp.body == dynamics::BodyKind::kPlate   ? 0
              : pp.body == dynamics::BodyKind::kCrank ? 1 + 2 * pp.leg
              : pp.body == dynamics::BodyKind::kRod   ? 2 + 2 * pp.leg
                                                      : -1;
    out.scene.push_back(sp);
  }
  out.dof = model.n;
  out.structural = model.structural;
  out.moving_mass_kg = dynamics::moving_mass_kg(plant.robot()) + c.base.payload.mass_kg;
  const std::vector<Mode> modes = solve_modes(model);
  const double length = plant.robot().legs[0].p_PBall_P.head<2>().norm();
  for (const Mode& m : modes) {
    for (int k = 0; k < 6; ++k) out.effective_mass_sum[k] += m.effective_mass[k];
    if (m.frequency_Hz <= 0.0) {
      out.verdict = Verdict::kError;
      out.error = fmt::format("case '{}': the equilibrium is unstable (a mode of negative stiffness, {:.3g} Hz): the "
                              "preload buckles the mechanism",
                              c.name, m.frequency_Hz);
      out.headline = out.error;
      return out;
    }
    const bool in_band = c.avoid_band_Hz && m.frequency_Hz >= c.avoid_band_Hz->first && m.frequency_Hz <= c.avoid_band_Hz->second;
    if (in_band) out.in_band_Hz.push_back(m.frequency_Hz);
    if (static_cast<int>(out.modes.size()) < c.count) {
      ModeResult r;
      r.frequency_Hz = m.frequency_Hz;
      r.damping_ratio = m.damping_ratio;
      r.effective_mass = m.effective_mass;
      r.shape = mode_shape(model, m.phi, length);
      r.in_band = in_band;
      out.modes.push_back(r);
    }
  }
  out.verdict = out.in_band_Hz.empty() ? Verdict::kPass : Verdict::kFail;
  if (c.avoid_band_Hz) {
    // A margin for the band: how far the nearest mode is from it, as a fraction of its edge.
    double margin = std::numeric_limits<double>::infinity();
    for (const Mode& m : modes) {
      const auto [lo, hi] = *c.avoid_band_Hz;
      const double d = m.frequency_Hz < lo ? (lo - m.frequency_Hz) / lo : m.frequency_Hz > hi ? (m.frequency_Hz - hi) / hi : -1.0;
      margin = std::min(margin, d);
    }
    out.governing.consider("avoid_band", fmt::format("{:g}-{:g} Hz", c.avoid_band_Hz->first, c.avoid_band_Hz->second), margin);
  }
  std::string first;
  for (std::size_t i = 0; i < std::min<std::size_t>(4, out.modes.size()); ++i) {
    first += fmt::format("{}{:.1f}", i ? ", " : "", out.modes[i].frequency_Hz);
  }
  out.headline = fmt::format("{} modes ({} DoF{}): {} Hz ...{}", out.modes.size(), out.dof,
                             out.structural ? ", compliant structure" : ", rigid structure", first,
                             out.in_band_Hz.empty() ? "" : fmt::format("; {} inside the avoid band", out.in_band_Hz.size()));
  return out;
}

std::unique_ptr<Outcome> ModalAnalysis::run(const RunContext& context) const {
  return std::make_unique<ModalOutcome>(modal_analysis(context.plant(), case_));
}

// The results another process gets (loads/archive.h).
STEWIE_OUTCOME_FIELDS(ModalOutcome, x.equilibrium, x.body_origin_B, x.skeleton, x.scene, x.modes, x.dof, x.structural, x.moving_mass_kg, x.effective_mass_sum, x.in_band_Hz)

}  // namespace stewie::loads
