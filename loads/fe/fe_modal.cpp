#include "loads/fe/fe_modal.h"

#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "dynamics/plant.h"
#include "loads/fe/calculix.h"

namespace stewie::loads {

std::unique_ptr<Outcome> FeModalAnalysis::run(const RunContext& context) const {
  auto out = make_blank_outcome<FeModalOutcome>(case_, type());
  const dynamics::Robot& robot = context.plant().robot();
  auto fail = [&](const std::string& why) { return fe::failed(std::move(out), why); };
  std::string why;
  const auto ref = fe::find_part(robot, case_.part, &why);
  if (!ref) return fail("part: " + why);
  out->part_label = ref->label;
  try {
    context.progress().update(0.0);
    const fe::PartModel m = fe::build_part_model(robot, *ref, case_.mesh, case_.print_knockdown, case_.cad_density);
    out->mesh = fe::MeshInfo::of(m.mesh, case_.mesh);
    out->material = m.material;
    fe::Problem p;
    p.mesh = &m.mesh;
    p.material = {m.material.E_Pa, m.material.nu, m.material.rho_kgpm3};
    if (case_.supports == FeModalCase::Supports::kPaper) {
      out->fixed_seats = fe::hold_ball_seats(m, &p.supports);
      if (out->fixed_seats.empty()) {
        return fail(fmt::format("supports: paper holds the ball-joint seats, and {} has none (use supports: free)", ref->label));
      }
    }
    const int rigid = case_.supports == FeModalCase::Supports::kFree ? 6 : 0;
    context.progress().update(0.3);
    const fe::ModalSolution s = fe::solve_modal(p, case_.modes + rigid);
    out->solve_seconds = s.solve_seconds;
    out->total_mass = s.total_mass;
    out->surface = fe::Surface::of(m.mesh);
    // A free part's rigid motions: the modes far below the first elastic one.
    std::size_t first = 0;
    if (rigid > 0) {
      const double top = s.frequency_hz.back();
      while (first < s.frequency_hz.size() && s.frequency_hz[first] < 1e-3 * top) ++first;
    }
    out->rigid_modes = static_cast<int>(first);
    for (std::size_t k = first; k < s.frequency_hz.size(); ++k) {
      FeMode mode;
      mode.frequency_Hz = s.frequency_hz[k];
      mode.participation = s.participation[k];
      mode.effective_mass = s.effective_mass[k];
      double largest = 0;
      for (int n : out->surface.node_of) largest = std::max(largest, s.shapes[k][n].norm());
      for (int n : out->surface.node_of) mode.surface_shape.push_back(largest > 0 ? s.shapes[k][n] / largest : s.shapes[k][n]);
      out->modes.push_back(std::move(mode));
    }
    if (out->modes.empty()) return fail("CalculiX found no elastic mode");
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  out->margin = case_.min_frequency_Hz > 0 ? out->modes.front().frequency_Hz / case_.min_frequency_Hz - 1.0
                                           : std::numeric_limits<double>::infinity();
  out->governing.consider("fe_frequency", out->part_label, out->margin);
  out->verdict = out->margin >= 0 ? Verdict::kPass : Verdict::kFail;
  out->headline = fmt::format("{}: first mode {:.5g} Hz ({}), {} nodes, {} C3D10", out->part_label,
                              out->modes.front().frequency_Hz,
                              case_.supports == FeModalCase::Supports::kPaper ? "ball seats fixed" : "free", out->mesh.nodes,
                              out->mesh.elements);
  return out;
}

STEWIE_OUTCOME_FIELDS(FeModalOutcome, x.part_label, x.mesh, x.material, x.fixed_seats, x.rigid_modes, x.modes,
                      x.total_mass, x.margin, x.surface, x.solve_seconds)

}  // namespace stewie::loads
