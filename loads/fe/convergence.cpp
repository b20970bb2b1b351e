#include "loads/fe/convergence.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>

namespace stewie::loads::fe {

const char* to_string(Convergence c) {
  switch (c) {
    case Convergence::kMonotonic: return "monotonic";
    case Convergence::kOscillatory: return "oscillatory";
    case Convergence::kDivergent: return "divergent";
    case Convergence::kConverged: return "converged";
  }
  return "?";
}

Richardson richardson(std::array<MeshValue, 3> v) {
  for (const MeshValue& m : v) {
    if (!(m.size_m > 0) || !std::isfinite(m.size_m) || !std::isfinite(m.value)) {
      throw std::invalid_argument(
          fmt::format("a convergence study needs positive sizes and finite values (got size {} m, value {})", m.size_m,
                      m.value));
    }
  }
  std::sort(v.begin(), v.end(), [](const MeshValue& a, const MeshValue& b) { return a.size_m < b.size_m; });
  const auto& [h1, f1] = v[0];
  const auto& [h2, f2] = v[1];
  const auto& [h3, f3] = v[2];
  Richardson out;
  out.ratio_fine = h2 / h1;
  out.ratio_coarse = h3 / h2;
  const double l21 = std::log(out.ratio_fine), l32 = std::log(out.ratio_coarse);
  if (out.ratio_fine < 1.05 || out.ratio_coarse < 1.05) {
    throw std::invalid_argument(fmt::format(
        "the meshes' sizes {}, {}, {} m are too close (each refinement ratio must be at least 1.05)", h1, h2, h3));
  }
  if (l21 > 1.5 * l32 || l32 > 1.5 * l21) {
    throw std::invalid_argument(fmt::format("the refinement ratios {:.3g} and {:.3g} are too different for one order",
                                            out.ratio_fine, out.ratio_coarse));
  }
  const double e21 = f2 - f1, e32 = f3 - f2;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.R = e32 != 0 ? e21 / e32 : (e21 != 0 ? std::numeric_limits<double>::infinity() : 0.0);
  out.order = out.extrapolated = out.gci_fine = out.gci_fine_abs = nan;
  if (e21 == 0) {
    out.convergence = Convergence::kConverged;
    out.extrapolated = f1;
    out.gci_fine = out.gci_fine_abs = 0.0;
    out.message = fmt::format("converged: the two finest meshes give {} exactly", f1);
    return out;
  }
  if (out.R < 0 || out.R >= 1) {
    out.convergence = out.R < 0 ? Convergence::kOscillatory : Convergence::kDivergent;
    out.message = fmt::format("{}: {} on the finest mesh, {} and {} on the coarser (R = {:.3g}): no order, no "
                              "extrapolation",
                              to_string(out.convergence), f1, f2, f3, out.R);
    return out;
  }
  // e32 / e21 = r21^p (r32^p - 1) / (r21^p - 1): the fixed point p = (ln(e32 / e21) + q(p)) / ln r21
  // with q(p) = ln((r21^p - 1) / (r32^p - 1)), exact at once (q = 0) for equal ratios. A
  // contraction while the ratios' logs are within a factor 2 of each other.
  const double ln_ratio = std::log(e32 / e21);
  double p = ln_ratio / l21;
  for (int k = 0; k < 200; ++k) {
    const double q = std::log(std::expm1(p * l21) / std::expm1(p * l32));
    const double next = std::abs(ln_ratio + q) / l21;
    const bool done = std::abs(next - p) <= 1e-14 * std::max(1.0, p);
    p = next;
    if (done) break;
  }
  out.convergence = Convergence::kMonotonic;
  out.order = p;
  const double denominator = std::expm1(p * l21);  // r21^p - 1
  out.extrapolated = f1 + (f1 - f2) / denominator;
  out.gci_fine_abs = kGciSafetyFactor * std::abs(f1 - f2) / denominator;
  out.gci_fine = f1 != 0 ? out.gci_fine_abs / std::abs(f1) : nan;
  out.message = fmt::format("monotonic: observed order {:.3g}, extrapolated {:.6g} against {:.6g} on the finest mesh, "
                            "GCI of the finest {:.3g} ({:.3g} %)",
                            p, out.extrapolated, f1, out.gci_fine_abs, 100 * out.gci_fine);
  return out;
}

}  // namespace stewie::loads::fe
