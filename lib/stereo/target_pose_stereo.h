// SPDX-License-Identifier: GPL-2.0-or-later
// Target pose by stereo: the target's points seen by both cameras are triangulated (general
// solution, `auto` by default), c1Mo follows by absolute orientation (Horn 1987), then (by default)
// Levenberg-Marquardt refines it on the reprojection error in both images, the rig held fixed.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "stereo/absolute_orientation.h"
#include "stereo/general_solution.h"

namespace asv {

struct StereoTargetPose {
  Pose c1Mo;
  double rms_m = 0.0;             ///< absolute-orientation residual
  std::size_t points_used = 0;    ///< points with a usable reconstruction
  double initial_reprojection_rms_px = 0.0;  ///< of the absolute-orientation pose, over both images
  double reprojection_rms_px = 0.0;          ///< after the refinement
};

/// `object` in the target frame, `pixels1` / `pixels2` the same points in each camera. Points whose
/// reconstruction is not usable (behind a camera, parallel rays, ...) are left out; throws
/// asv::DegenerateError if fewer than 3 remain, asv::InputError for mismatched sizes.
StereoTargetPose stereoTargetPose(const StereoRig& rig, const std::vector<Eigen::Vector3d>& object,
                                  const std::vector<Eigen::Vector2d>& pixels1, const std::vector<Eigen::Vector2d>& pixels2,
                                  const StereoOptions& options = {});

}  // namespace asv
