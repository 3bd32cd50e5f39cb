// SPDX-License-Identifier: GPL-2.0-or-later
// Batch reconstruction of N pixel pairs in structure-of-arrays buffers: no allocation per point,
// optional second thread. The same kernel as reconstruct() (stereo/kernel.h).
#pragma once

#include <cstddef>
#include <cstdint>

#include "stereo/general_solution.h"

namespace asv {

/// Distorted pixels (ViSP convention) of N points in both cameras.
struct PixelPairsView {
  const double* u1 = nullptr;
  const double* v1 = nullptr;
  const double* u2 = nullptr;
  const double* v2 = nullptr;
  std::size_t size = 0;
};

/// Outputs; `status` and `conditioning` are optional (nullptr: not written).
struct PointsView {
  double* x = nullptr;
  double* y = nullptr;
  double* z = nullptr;
  std::uint8_t* status = nullptr;   ///< PointStatus per point
  double* conditioning = nullptr;
};

struct BatchOptions {
  StereoOptions stereo;
  unsigned threads = 1;  ///< 1 or 2 (this project's machines have 2 cores)
};

/// Points in C1. Throws asv::InputError for null buffers or threads outside 1..2.
void reconstructBatch(const StereoRig& rig, const PixelPairsView& in, const PointsView& out, const BatchOptions& options = {});

}  // namespace asv
