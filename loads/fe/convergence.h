#pragma once
// A mesh-convergence study of one result on three meshes: Richardson extrapolation and Roache's
// grid convergence index (P. J. Roache, Verification and Validation in Computational Science and
// Engineering, 1998; the steps of Celik et al., "Procedure for estimation and reporting of
// uncertainty due to discretization in CFD applications", J. Fluids Eng. 130 (2008) 078001).
//
// With sizes h1 < h2 < h3 and values f1, f2, f3 (finest first), e21 = f2 - f1, e32 = f3 - f2
// and R = e21 / e32: 0 < R < 1 is monotonic convergence, the only case with an observed order
// p (from e32 / e21 = r^p for a constant ratio r; for slightly different ratios Celik's fixed
// point). Then f_ext = f1 + (f1 - f2) / (r21^p - 1) and GCI_fine = 1.25 |(f1 - f2) / f1| /
// (r21^p - 1), the relative error band of f1. An observed order far from the method's formal
// one means the meshes are not yet in the asymptotic range and the band is not to be trusted.

#include <array>
#include <string>

namespace stewie::loads::fe {

/// One mesh's result: its element size and the value it gave.
struct MeshValue {
  double size_m = 0.0;
  double value = 0.0;
};

enum class Convergence {
  kMonotonic,    ///< 0 < R < 1: an order, an extrapolated value and a GCI
  kOscillatory,  ///< R < 0: the differences change sign
  kDivergent,    ///< R >= 1: the finer pair differs as much as the coarser pair or more
  kConverged,    ///< e21 = 0: the two finest meshes agree exactly (the GCI is 0)
};

struct Richardson {
  Convergence convergence = Convergence::kDivergent;
  double ratio_fine = 0.0;    ///< r21 = h2 / h1
  double ratio_coarse = 0.0;  ///< r32 = h3 / h2
  double R = 0.0;             ///< e21 / e32 (infinite when e32 = 0 and e21 is not)
  /// The observed order, the extrapolated value and the finest's GCI (relative to |f1|, and the
  /// same band in the value's units): NaN unless kMonotonic (kConverged: f1 and 0).
  double order = 0.0;
  double extrapolated = 0.0;
  double gci_fine = 0.0;
  double gci_fine_abs = 0.0;
  std::string message;  ///< one line for a report: the case, and the numbers when monotonic
};

/// Roache's safety factor for a study of three or more meshes.
inline constexpr double kGciSafetyFactor = 1.25;

/// The study of three results, in any order. Throws std::invalid_argument unless the sizes are
/// positive, finite and distinct (each ratio at least 1.05), the values finite, and the two
/// ratios within a factor 1.5 of each other in log (a roughly constant refinement ratio).
Richardson richardson(std::array<MeshValue, 3> results);

/// "monotonic", "oscillatory", "divergent", "converged".
const char* to_string(Convergence c);

}  // namespace stewie::loads::fe
