// SPDX-License-Identifier: GPL-2.0-or-later
// The paper's section 5.1 chain on the reference set-up (docs/math.md §6): views of the planar grid at
// stations S0-S3 in both cameras -> Tsai per camera and station (eq 7-9) -> hand-eye from the
// motions (eq 14-17) -> camera 2 by eq 18 -> the hemisphere at pose P by eq 21 -> {R}.
// And asv's robust chain on the same images, for the comparisons beyond the paper.
#pragma once

#include <cstdint>
#include <vector>

#include "calibration/hand_eye.h"
#include "calibration/tsai.h"
#include "paper/reference_setup.h"

namespace asv::paper {

enum class Chain {
  Paper,   ///< Tsai closed form, paper hand-eye on consecutive motions, eq 18 and intrinsics from S0, eq 21
  Robust,  ///< Tsai + refinement, refined hand-eye on all pairs, eq 18 averaged over the stations, lsq depth
};

struct ChainOptions {
  Chain chain = Chain::Paper;
  double pixel_noise_px = 0.0;  ///< Gaussian sigma per pixel coordinate on the calibration images
  std::uint64_t seed = 1;
};

struct CalibratedRig {
  CameraModel camera1, camera2;
  Pose eMc1, eMc2, c2Mc1, rMo;
  std::vector<TsaiResult> tsai1, tsai2;  ///< per station
  HandEyeResult hand_eye;
  StereoRig rig() const { return StereoRig(camera1, camera2, c2Mc1); }
};

/// Calibrates both cameras, the hand-eye transform and camera 2 from synthetic views of the grid.
CalibratedRig calibrateChain(const ReferenceSetup& truth, const ChainOptions& options);

/// Errors of every calibrated parameter against the truth.
struct ParameterErrors {
  double fx1_px, fy1_px, k1, fx2_px, fy2_px, k2;
  PoseDistance eMc1, eMc2, c2Mc1, rMo;
};
ParameterErrors parameterErrors(const ReferenceSetup& truth, const CalibratedRig& calibrated);

/// The depth method each chain uses.
StereoMethod depthMethod(Chain chain);

}  // namespace asv::paper
