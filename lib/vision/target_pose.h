// SPDX-License-Identifier: GPL-2.0-or-later
// The target pose cMo from 2D-3D correspondences with a ViSP camera model (kud/kdu honoured):
// pixels are converted to normalised coordinates by ViSP's perspectiveProjWithDistortion when the
// camera has it, then vpPose (Dementhon/Lagrange, then virtual visual servoing).
#pragma once

#include <Eigen/Core>
#include <vector>
#include <visp3/core/vpCameraParameters.h>

#include "geometry/pose.h"

namespace asv {

struct TargetPose {
  Pose cMo;
  double reprojection_rms_px = 0.0;
};

/// Throws asv::InputError for fewer than 4 points or mismatched sizes, asv::DegenerateError when
/// vpPose fails.
TargetPose estimateTargetPose(const std::vector<Eigen::Vector3d>& object, const std::vector<Eigen::Vector2d>& pixels,
                              const vpCameraParameters& cam);

}  // namespace asv

#include <memory>
#include <optional>
#include <visp3/core/vpImage.h>

#include "vision/target.h"

namespace asv {

/// Finds the target in a gray image and estimates cMo (nullopt if not found). `visp_compatible`:
/// AprilTag corners as the detector gives them and vpDetectorAprilTag::getPose
/// (HOMOGRAPHY_VIRTUAL_VS), i.e. ViSP's tutorials; otherwise corners shifted by -0.5 px (PLATFORM.md)
/// and estimateTargetPose. Chessboards take the same path either way.
std::optional<TargetPose> targetPoseFromImage(const vpImage<unsigned char>& image, const TargetSpec& spec,
                                              const vpCameraParameters& cam, bool visp_compatible);

/// The same for a stream of images: the AprilTag detector (whose decode tables cost far more to
/// build than a detection) is made once.
class TargetFinder {
 public:
  TargetFinder(const TargetSpec& spec, bool visp_compatible);
  ~TargetFinder();
  TargetFinder(const TargetFinder&) = delete;
  TargetFinder& operator=(const TargetFinder&) = delete;
  std::optional<TargetPose> find(const vpImage<unsigned char>& image, const vpCameraParameters& cam);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace asv
