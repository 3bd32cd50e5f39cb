// SPDX-License-Identifier: GPL-2.0-or-later
// Batch reconstruction of N pixel pairs in structure-of-arrays buffers: no allocation per point,
// optional second thread. The same kernel as reconstruct() (stereo/kernel.h).
#pragma once

#include <cstddef>
#include <cstdint>

#include "stereo/general_solution.h"

namespace asv {

/// Distorted pixels (ViSP convention) of N points in both cameras: point i's u1 is u1[i * stride].
/// stride 1 is structure-of-arrays; an (N, 4) row-major array of (u1, v1, u2, v2) rows is
/// u1 = data, v1 = data + 1, ..., stride 4.
struct PixelPairsView {
  const double* u1 = nullptr;
  const double* v1 = nullptr;
  const double* u2 = nullptr;
  const double* v2 = nullptr;
  std::size_t size = 0;
  std::size_t stride = 1;
};

/// Outputs; `status` and `conditioning` are optional (nullptr: not written) and always dense.
/// Point i's x is x[i * stride] (an (N, 3) row-major array: x = data, y = data + 1, z = data + 2, stride 3).
struct PointsView {
  double* x = nullptr;
  double* y = nullptr;
  double* z = nullptr;
  std::uint8_t* status = nullptr;   ///< PointStatus per point
  double* conditioning = nullptr;
  std::size_t stride = 1;
};

struct BatchOptions {
  StereoOptions stereo;
  unsigned threads = 1;  ///< 1 or 2 (this project's machines have 2 cores)
};

/// Points in C1. Throws asv::InputError for null buffers, a zero stride or threads outside 1..2.
/// Dense buffers (both strides 1) take the vectorised path; strided ones a plain loop.
void reconstructBatch(const StereoRig& rig, const PixelPairsView& in, const PointsView& out, const BatchOptions& options = {});

}  // namespace asv
