#pragma once
// Modal cases: the natural frequencies, damping ratios, effective masses and shapes of the
// mechanism about its loaded equilibrium (the servos' and the structure's compliance, with the
// preload's geometric stiffness), against a frequency band to avoid.

#include <optional>

#include "loads/vibration/vibration.h"
#include "loads/archive.h"

namespace stewie::loads {

struct ModalCase {
  std::string name;
  VibrationBase base;
  int count = 12;  ///< modes reported (lowest first)
  std::optional<std::pair<double, double>> avoid_band_Hz;
};

/// One body's displacement in a mode shape, scaled so the largest displacement of any body
/// (its origin's translation, or its rotation times the robot's ball radius) is 1 mm.
struct BodyShape {
  std::string body;
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();
};
template <class A>
void io(A& a, BodyShape& x) { fields(a, x.body, x.translation_m, x.rotation_rad); }


struct ModeResult {
  double frequency_Hz = 0.0;
  double damping_ratio = 0.0;
  std::array<double, 6> effective_mass = {0, 0, 0, 0, 0, 0};
  std::vector<BodyShape> shape;
  bool in_band = false;
};
template <class A>
void io(A& a, ModeResult& x) { fields(a, x.frequency_Hz, x.damping_ratio, x.effective_mass, x.shape, x.in_band); }


/// A line of the robot's skeleton on one body (for drawing mode shapes).
struct SkeletonSegment {
  Eigen::Vector3d a_B, b_B;
  int body = 0;  ///< index into each mode's shape
};
template <class A>
void io(A& a, SkeletonSegment& x) { fields(a, x.a_B, x.b_B, x.body); }


/// A placed part, for the animated glTF of the mode shapes.
struct ScenePart {
  std::string name;
  std::shared_ptr<const geometry::TriangleMesh> mesh;
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();  ///< at the equilibrium
  int body = -1;  ///< index into each mode's shape; -1: the fixed base
};
template <class A>
void io(A& a, ScenePart& x) { fields(a, x.name, x.mesh, x.X_BS, x.body); }


/// Its results are shipped between processes with the fields STEWIE_OUTCOME_FIELDS lists in its .cpp: a field added here
/// is added there too.
struct ModalOutcome final : Outcome {
  void save_results(ArchiveWriter& a) const override;
  void load_results(ArchiveReader& a) override;
  ModalCase input;
  dynamics::Configuration equilibrium;
  std::vector<Eigen::Vector3d> body_origin_B;  ///< the shape bodies' origins at the equilibrium
  std::vector<SkeletonSegment> skeleton;
  std::vector<ScenePart> scene;
  std::vector<ModeResult> modes;  ///< the lowest `count`
  int dof = 0;                    ///< degrees of freedom of the linear model
  bool structural = false;        ///< with compliant links or joints
  double moving_mass_kg = 0.0;    ///< robot and payload
  /// Sums over every mode: with the structure compliant every base translation is a motion of
  /// the model, so each sum is the moving mass (a check); with rigid joints the joints carry
  /// the rest.
  std::array<double, 6> effective_mass_sum = {0, 0, 0, 0, 0, 0};
  std::vector<double> in_band_Hz;  ///< every mode (not just the reported) inside the band
};

class ModalAnalysis final : public Analysis {
 public:
  /// The `type:` of its cases in a study, in its outcomes and in report.json.
  static constexpr const char* kType = "modal";
  explicit ModalAnalysis(ModalCase c) : case_(std::move(c)) {}
  const std::string& name() const override { return case_.name; }
  const char* type() const override { return kType; }
  std::unique_ptr<Outcome> blank_outcome(const RunContext&) const override {
    return make_blank_outcome<ModalOutcome>(case_, type());
  }
  std::unique_ptr<Outcome> run(const RunContext& context) const override;

 private:
  ModalCase case_;
};

ModalOutcome modal_analysis(const dynamics::Plant& plant, const ModalCase& c);

/// The shape of a mode as each body's displacement (scaled as BodyShape says).
std::vector<BodyShape> mode_shape(const dynamics::LinearModel& model, const Eigen::VectorXd& phi, double length_m);

}  // namespace stewie::loads
