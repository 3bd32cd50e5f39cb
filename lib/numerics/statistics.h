// SPDX-License-Identifier: GPL-2.0-or-later
// Order statistics of samples that may hold failures (NaN, infinity).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace asv {

/// The q-quantile (0 <= q <= 1) of the finite values, by the nearest rank round(q (n - 1));
/// NaN when no value is finite.
inline double finiteQuantile(std::vector<double> values, double q) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double x) { return !std::isfinite(x); }), values.end());
  if (values.empty()) return NAN;
  std::sort(values.begin(), values.end());
  const double rank = std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  return values[std::min(values.size() - 1, static_cast<std::size_t>(std::lround(rank)))];
}

}  // namespace asv
