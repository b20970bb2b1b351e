#pragma once
// Margins of safety, as every case states them (docs/loads.md): a margin >= 0 passes.

#include <limits>

namespace stewie::loads {

/// NASA-STD-5001 style margin of safety: allowable / (fos * applied) - 1. Infinite when
/// nothing is applied.
inline double margin_of_safety(double allowable, double fos, double applied) {
  if (applied <= 0.0) return std::numeric_limits<double>::infinity();
  return allowable / (fos * applied) - 1.0;
}

}  // namespace stewie::loads
