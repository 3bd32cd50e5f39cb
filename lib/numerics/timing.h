// SPDX-License-Identifier: GPL-2.0-or-later
// Wall-clock timing for the comparisons and benchmarks: the median of repeated runs.
#pragma once

#include <algorithm>
#include <chrono>
#include <vector>

#include "geometry/error.h"

namespace asv {

/// The median wall time, in seconds, of `runs` calls f(i), i = 0 .. runs-1 (the upper median for
/// an even count). Throws asv::InputError for runs < 1.
template <typename F>
double medianSeconds(int runs, F&& f) {
  if (runs < 1) throw InputError("timing: at least one run, got " + std::to_string(runs));
  std::vector<double> t;
  t.reserve(static_cast<std::size_t>(runs));
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f(i);
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(t.begin(), t.begin() + runs / 2, t.end());
  return t[static_cast<std::size_t>(runs / 2)];
}

}  // namespace asv
