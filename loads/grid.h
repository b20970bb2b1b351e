#pragma once
// The grids that sweeps walk: a clearance sweep's poses, an envelope's poses and loads.

namespace stewie::loads {

/// A closed range sampled at `steps` points (steps = 1: just `min`).
struct Range {
  double min = 0.0, max = 0.0;
  int steps = 1;
  double at(int i) const { return steps <= 1 ? min : min + (max - min) * i / (steps - 1); }
};

}  // namespace stewie::loads
