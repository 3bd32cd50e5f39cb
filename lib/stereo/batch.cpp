// SPDX-License-Identifier: GPL-2.0-or-later
#include "stereo/batch.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include "geometry/error.h"
#include "stereo/kernel.h"

namespace asv {
namespace {
using stereo_detail::RigConstants;
using stereo_detail::solvePoint;

// Plain loops over the shared kernel, cloned for x86-64-v4 (AVX-512), x86-64-v3 (AVX2 + FMA)
// and a baseline, so one binary runs everywhere and vectorises where it can. The constants are
// copied to the stack so that stores to the outputs cannot alias them.
// Strided: the strides are those of the views; dense: both are the constant 1, so that the
// compiler sees contiguous loads and stores.
template <StereoMethod M, bool Strided, bool Pinhole = false>
ASV_KERNEL_INLINE void loopBody(const RigConstants& constants, const double* __restrict u1, const double* __restrict v1,
                     const double* __restrict u2, const double* __restrict v2, double* __restrict x,
                     double* __restrict y, double* __restrict z, std::uint8_t* __restrict status,
                     double* __restrict cond, std::size_t begin, std::size_t end, std::size_t in_stride, std::size_t out_stride) {
  const RigConstants r = constants;
  const std::size_t si = Strided ? in_stride : 1, so = Strided ? out_stride : 1;
  if (status == nullptr && cond == nullptr) {
    for (std::size_t i = begin; i < end; ++i) {
      const auto o = solvePoint<M, false, Pinhole>(r, u1[i * si], v1[i * si], u2[i * si], v2[i * si]);
      x[i * so] = o.X;
      y[i * so] = o.Y;
      z[i * so] = o.Z;
    }
    return;
  }
  std::uint8_t st_scratch = 0;
  double cond_scratch = 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    const auto o = solvePoint<M, true, Pinhole>(r, u1[i * si], v1[i * si], u2[i * si], v2[i * si]);
    x[i * so] = o.X;
    y[i * so] = o.Y;
    z[i * so] = o.Z;
    (status ? status[i] : st_scratch) = o.status;
    (cond ? cond[i] : cond_scratch) = o.conditioning;
  }
}

#define ASV_BATCH_LOOP(NAME, METHOD, STRIDED, PINHOLE)                                                             \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void NAME(                       \
      const RigConstants& r, const double* u1, const double* v1, const double* u2, const double* v2, double* x,   \
      double* y, double* z, std::uint8_t* status, double* cond, std::size_t begin, std::size_t end,              \
      std::size_t in_stride, std::size_t out_stride) {                                                           \
    loopBody<METHOD, STRIDED, PINHOLE>(r, u1, v1, u2, v2, x, y, z, status, cond, begin, end, in_stride, out_stride); \
  }

ASV_BATCH_LOOP(loopPaper, StereoMethod::Paper, false, false)
ASV_BATCH_LOOP(loopLsq, StereoMethod::Lsq, false, false)
ASV_BATCH_LOOP(loopOptimal, StereoMethod::Optimal, false, false)
ASV_BATCH_LOOP(loopAuto, StereoMethod::Auto, false, false)
ASV_BATCH_LOOP(loopPaperStrided, StereoMethod::Paper, true, false)
ASV_BATCH_LOOP(loopLsqStrided, StereoMethod::Lsq, true, false)
ASV_BATCH_LOOP(loopOptimalStrided, StereoMethod::Optimal, true, false)
ASV_BATCH_LOOP(loopAutoStrided, StereoMethod::Auto, true, false)
// Dense loops for rigs whose pixels are undistorted (both k = 0): a lens model's after its inverse.
ASV_BATCH_LOOP(loopPaperPinhole, StereoMethod::Paper, false, true)
ASV_BATCH_LOOP(loopLsqPinhole, StereoMethod::Lsq, false, true)
ASV_BATCH_LOOP(loopOptimalPinhole, StereoMethod::Optimal, false, true)
ASV_BATCH_LOOP(loopAutoPinhole, StereoMethod::Auto, false, true)
#undef ASV_BATCH_LOOP

using LoopFn = void (*)(const RigConstants&, const double*, const double*, const double*, const double*, double*, double*,
                        double*, std::uint8_t*, double*, std::size_t, std::size_t, std::size_t, std::size_t);

LoopFn pick(StereoMethod m, bool strided, bool pinhole) {
  if (pinhole && !strided) {
    switch (m) {
      case StereoMethod::Paper: return loopPaperPinhole;
      case StereoMethod::Lsq: return loopLsqPinhole;
      case StereoMethod::Optimal: return loopOptimalPinhole;
      case StereoMethod::Auto: return loopAutoPinhole;
    }
  }
  switch (m) {
    case StereoMethod::Paper: return strided ? loopPaperStrided : loopPaper;
    case StereoMethod::Lsq: return strided ? loopLsqStrided : loopLsq;
    case StereoMethod::Optimal: return strided ? loopOptimalStrided : loopOptimal;
    case StereoMethod::Auto: return strided ? loopAutoStrided : loopAuto;
  }
  return strided ? loopAutoStrided : loopAuto;
}
/// One camera's pixels of a chunk as the undistorted pixels the kernel reads with k = 0.
void undistortChunk(const CameraModel& c, const double* u, const double* v, std::size_t stride, std::size_t n, double* uu, double* vu,
                    std::uint8_t* ok) {
  if (!c.hasLens()) {
    for (std::size_t i = 0; i < n; ++i) {
      uu[i] = u[i * stride];
      vu[i] = v[i * stride];
      ok[i] = 1;
    }
    return;
  }
  c.undistortPixelsMany(u, v, stride, n, uu, vu, ok);
}

/// A lens model's inverse is iterative: its pixels are undistorted a chunk at a time into dense
/// buffers of undistorted pixels, which the kernel (with k = 0 for that camera) then solves.
void undistortedChunks(const StereoRig& rig, const RigConstants& r, LoopFn loop, const PixelPairsView& in,
                       const PointsView& out, std::size_t begin, std::size_t end) {
  constexpr std::size_t kChunk = 256;
  double u1[kChunk], v1[kChunk], u2[kChunk], v2[kChunk];
  std::uint8_t ok1[kChunk], ok2[kChunk];
  const std::size_t si = in.stride, so = out.stride;
  for (std::size_t b = begin; b < end; b += kChunk) {
    const std::size_t n = std::min(kChunk, end - b);
    undistortChunk(rig.camera1(), in.u1 + b * si, in.v1 + b * si, si, n, u1, v1, ok1);
    undistortChunk(rig.camera2(), in.u2 + b * si, in.v2 + b * si, si, n, u2, v2, ok2);
    std::uint8_t* status = out.status ? out.status + b : nullptr;
    double* cond = out.conditioning ? out.conditioning + b : nullptr;
    loop(r, u1, v1, u2, v2, out.x + b * so, out.y + b * so, out.z + b * so, status, cond, 0, n, 1, so);
    for (std::size_t i = 0; i < n; ++i) {
      if (ok1[i] && ok2[i]) continue;
      out.x[(b + i) * so] = out.y[(b + i) * so] = out.z[(b + i) * so] = NAN;
      if (status) status[i] = std::uint8_t(PointStatus::OutsideDistortion);
      if (cond) cond[i] = 0.0;
    }
  }
}
}  // namespace

void reconstructBatch(const StereoRig& rig, const PixelPairsView& in, const PointsView& out, const BatchOptions& options) {
  if (in.size > 0 && (!in.u1 || !in.v1 || !in.u2 || !in.v2 || !out.x || !out.y || !out.z)) {
    throw InputError("reconstructBatch: input and output coordinate buffers must not be null");
  }
  if (in.stride == 0 || out.stride == 0) throw InputError("reconstructBatch: strides must be >= 1");
  if (options.threads < 1 || options.threads > 2) {
    throw InputError("reconstructBatch: threads must be 1 or 2, got " + std::to_string(options.threads));
  }
  const RigConstants r = stereo_detail::makeConstants(rig, options.stereo.near_singular_threshold);
  const bool lens = rig.camera1().hasLens() || rig.camera2().hasLens();
  const bool pinhole = r.k1 == 0.0 && r.k2 == 0.0;  // a lens camera's k is 0 in the constants
  const LoopFn loop = pick(options.stereo.method, in.stride != 1 || out.stride != 1, pinhole);
  const LoopFn chunk_loop = pick(options.stereo.method, out.stride != 1, pinhole);
  const auto run = [&](std::size_t b, std::size_t e) {
    if (lens) {
      undistortedChunks(rig, r, chunk_loop, in, out, b, e);
      return;
    }
    loop(r, in.u1, in.v1, in.u2, in.v2, out.x, out.y, out.z, out.status, out.conditioning, b, e, in.stride, out.stride);
  };
  if (options.threads == 1 || in.size < 4096) {
    run(0, in.size);
    return;
  }
  const std::size_t half = (in.size / 2) & ~std::size_t(7);  // keep both halves aligned to 8 points
  std::thread second(run, half, in.size);
  run(0, half);
  second.join();
}

}  // namespace asv
