#pragma once
// type: fe_modal: one part's natural frequencies and mode shapes by finite elements (Gmsh
// C3D10, CalculiX *FREQUENCY): free (its six rigid motions found and set apart), or with the
// ball-joint seats fixed as the paper did. docs/fe.md.

#include <array>
#include <string>
#include <vector>

#include "loads/analysis.h"
#include "loads/fe/fe_result.h"
#include "loads/fe/part_model.h"

namespace stewie::loads {

struct FeModalCase {
  std::string name;
  std::string part;
  fe::MeshSpec mesh;
  double print_knockdown = -1.0;
  bool cad_density = false;
  enum class Supports { kFree, kPaper } supports = Supports::kPaper;
  int modes = 5;                  ///< elastic modes reported
  double min_frequency_Hz = 0.0;  ///< 0: no check; else the first elastic mode must be above it
  fe::Reference reference;  ///< figures to compare with (the paper's)
};

struct FeMode {
  double frequency_Hz = 0.0;
  std::array<double, 6> participation{};   ///< x, y, z, about x, y, z
  std::array<double, 6> effective_mass{};  ///< kg, kg, kg, kg m^2, kg m^2, kg m^2
  std::vector<Eigen::Vector3d> surface_shape;  ///< at the surface's vertices, unit largest
};
template <class A>
void io(A& a, FeMode& x) {
  fields(a, x.frequency_Hz, x.participation, x.effective_mass, x.surface_shape);
}

struct FeModalOutcome final : Outcome {
  void save_results(ArchiveWriter& a) const override;
  void load_results(ArchiveReader& a) override;
  FeModalCase input;
  std::string part_label;
  fe::MeshInfo mesh;
  fe::ModelMaterial material;
  std::vector<std::string> fixed_seats;
  int rigid_modes = 0;                    ///< free: the modes below 1 % of the first elastic one
  std::vector<FeMode> modes;              ///< elastic
  std::array<double, 6> total_mass{};     ///< CalculiX's total effective mass (free: the part's own)
  double margin = 0.0;                    ///< first mode against min_frequency_Hz (infinite without)
  fe::Surface surface;
  double solve_seconds = 0.0;
};

class FeModalAnalysis final : public Analysis {
 public:
  static constexpr const char* kType = "fe_modal";
  explicit FeModalAnalysis(FeModalCase c) : case_(std::move(c)) {}
  const std::string& name() const override { return case_.name; }
  const char* type() const override { return kType; }
  std::unique_ptr<Outcome> blank_outcome(const RunContext&) const override {
    return make_blank_outcome<FeModalOutcome>(case_, type());
  }
  std::unique_ptr<Outcome> run(const RunContext& context) const override;

 private:
  FeModalCase case_;
};

}  // namespace stewie::loads
