#pragma once
// type: fe_static: one part's stresses and deflections by finite elements (Gmsh C3D10 mesh,
// CalculiX solve) under the mechanism's loads: a quasi-static case's joint reactions spread
// over the part's seats, its own inertia, and for the plate the payload and plate force. Or,
// `supports: paper`, the paper's Ansys set-up: the ball-joint seats fixed and the plate loaded.
// docs/fe.md has the method, its assumptions and its verification.

#include <optional>
#include <string>
#include <vector>

#include "loads/analysis.h"
#include "loads/fe/fe_result.h"
#include "loads/fe/part_model.h"
#include "loads/statics/envelope.h"
#include "loads/transient/transient.h"
#include "loads/statics/quasi_static.h"

namespace stewie::loads {

struct FeStaticCase {
  std::string name;
  std::string part;  ///< `part:` as written (fe::find_part)
  fe::MeshSpec mesh;
  double print_knockdown = -1.0;  ///< < 0: the material's default (fe::default_print_knockdown)
  bool cad_density = false;       ///< `mass: cad`: the material's density, not the declared mass
  enum class Supports { kInertiaRelief, kPaper } supports = Supports::kInertiaRelief;
  /// The loads: the quasi-static case named by `loads_from` (copied when the study is read), or
  /// the case's own load_factor_g, plate_force_N, payload and pose.
  QuasiStaticCase loads;
  std::string loads_from;  ///< empty: the case's own
  /// loads_from an envelope: its sweep (run again, without its CSV and self-check), whose worst
  /// force on any of the part's joints gives the quasi-static case above.
  std::optional<EnvelopeCase> envelope;
  /// loads_from a transient: it runs again, and the instant of the largest force on any of the
  /// part's joints gives the reactions and the part's motion (its inertia field).
  std::optional<TransientCase> transient;
  /// Mesh convergence: also solve at 2x and sqrt(2)x the size, Richardson-extrapolate.
  bool convergence = false;
  bool iterative_solver = false;  ///< `solver: iterative` (CalculiX's conjugate gradients)
  fe::Reference reference;  ///< figures to compare with (the paper's)
};

/// One mesh of a convergence study.
struct FeConvergencePoint {
  double size_m = 0.0;
  int elements = 0;
  double max_von_mises_Pa = 0.0;
  double max_displacement_m = 0.0;
};
template <class A>
void io(A& a, FeConvergencePoint& x) {
  fields(a, x.size_m, x.elements, x.max_von_mises_Pa, x.max_displacement_m);
}

struct FeStaticOutcome final : Outcome {
  void save_results(ArchiveWriter& a) const override;
  void load_results(ArchiveReader& a) override;
  FeStaticCase input;
  std::string part_label;         ///< "plate.top_plate"
  std::string loads_note;         ///< where the loads come from (an envelope: its worst case)
  fe::MeshInfo mesh;
  fe::ModelMaterial material;
  std::vector<fe::SeatLoad> seat_loads;  ///< what each seat carries (S frame)
  std::vector<std::string> fixed_seats;  ///< supports: paper
  /// The loads' resultant (S) and the largest single seat load: a balanced load (inertia
  /// relief) has |resultant| / largest near round-off.
  Eigen::Vector3d load_resultant_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d load_moment_resultant_Nm = Eigen::Vector3d::Zero();  ///< about the part frame's origin
  double largest_load_N = 0.0;
  Eigen::Vector3d support_reaction_N = Eigen::Vector3d::Zero();  ///< CalculiX's, at the supports
  double max_von_mises_Pa = 0.0;
  fe::Location max_von_mises_at;
  double max_displacement_m = 0.0;
  fe::Location max_displacement_at;
  double margin_yield = 0.0, margin_ultimate = 0.0;
  /// A crank or rod: link_loads' beam stress of the same case (0 when the body has no section).
  double beam_von_mises_Pa = 0.0;
  std::string governs;  ///< which stress the verdict takes, and why
  std::vector<FeConvergencePoint> convergence;  ///< coarse to fine; empty unless asked
  double extrapolated_von_mises_Pa = 0.0, extrapolated_displacement_m = 0.0;
  double discretisation_error_von_mises = 0.0, discretisation_error_displacement = 0.0;  ///< relative (GCI)
  std::string convergence_note;
  fe::Surface surface;
  std::vector<double> node_von_mises_Pa;                ///< every node
  std::vector<Eigen::Vector3d> node_displacement_m;     ///< every node
  std::vector<Eigen::Vector3d> node_p_S_m;              ///< every node
  double solve_seconds = 0.0;
};

class FeStaticAnalysis final : public Analysis {
 public:
  static constexpr const char* kType = "fe_static";
  explicit FeStaticAnalysis(FeStaticCase c) : case_(std::move(c)) {}
  const std::string& name() const override { return case_.name; }
  const char* type() const override { return kType; }
  std::unique_ptr<Outcome> blank_outcome(const RunContext&) const override {
    return make_blank_outcome<FeStaticOutcome>(case_, type());
  }
  std::unique_ptr<Outcome> run(const RunContext& context) const override;
  std::optional<SizeEstimate> estimate(const dynamics::Plant& plant, int threads) const override {
    if (case_.envelope) return estimate_envelope(plant, *case_.envelope, threads);
    return std::nullopt;
  }
  const FeStaticCase& spec() const { return case_; }

 private:
  FeStaticCase case_;
};

}  // namespace stewie::loads
