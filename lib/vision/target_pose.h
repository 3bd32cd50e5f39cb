// SPDX-License-Identifier: GPL-2.0-or-later
// The target pose cMo from 2D-3D correspondences with a ViSP camera model (kud/kdu honoured):
// pixels are converted to normalised coordinates by ViSP's perspectiveProjWithDistortion when the
// camera has it, then vpPose (Dementhon/Lagrange, then virtual visual servoing).
#pragma once

#include <Eigen/Core>
#include <vector>
#include <visp3/core/vpCameraParameters.h>

#include "camera/camera_model.h"
#include "geometry/pose.h"

namespace asv {

struct TargetPose {
  Pose cMo;
  double reprojection_rms_px = 0.0;
};

/// RMS (px) over the points of the distance between each pixel and the projection of its object
/// point at cMo through `cam` (ViSP's projection, distortion included).
double reprojectionRms(const std::vector<Eigen::Vector3d>& object, const std::vector<Eigen::Vector2d>& pixels,
                       const vpCameraParameters& cam, const Pose& cMo);

/// Throws asv::InputError for fewer than 4 points or mismatched sizes, asv::DegenerateError when
/// vpPose fails.
TargetPose estimateTargetPose(const std::vector<Eigen::Vector3d>& object, const std::vector<Eigen::Vector2d>& pixels,
                              const vpCameraParameters& cam);

/// The same with an asv camera: a lens model's (Brown-Conrady, rational) pixels become undistorted
/// rays and vpPose runs on a unit pinhole; a camera with the paper's k or none goes through ViSP's
/// model as CameraModel::toVisp() gives it (the path above). The RMS is in pixels through `cam`.
/// Throws as above, and asv::DegenerateError for a corner where the lens cannot be inverted.
TargetPose estimateTargetPose(const std::vector<Eigen::Vector3d>& object, const std::vector<Eigen::Vector2d>& pixels,
                              const CameraModel& cam);

}  // namespace asv
