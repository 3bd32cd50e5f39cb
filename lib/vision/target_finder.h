// SPDX-License-Identifier: GPL-2.0-or-later
// The target (chessboard, AprilTag, AprilGrid) found in an image and its pose cMo.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <visp3/core/vpImage.h>

#include "vision/detector.h"
#include "vision/target.h"
#include "vision/target_pose.h"

namespace asv {

/// Finds the target in a gray image and estimates cMo (nullopt if not found). `visp_compatible`:
/// AprilTag corners as the detector gives them and vpDetectorAprilTag::getPose
/// (HOMOGRAPHY_VIRTUAL_VS), i.e. ViSP's tutorials; otherwise corners shifted by -0.5 px (docs/conventions.md)
/// and estimateTargetPose. Chessboards take the same path either way.
std::optional<TargetPose> targetPoseFromImage(const vpImage<unsigned char>& image, const TargetSpec& spec,
                                              const vpCameraParameters& cam, bool visp_compatible);

/// The target's points found in an image: object points in {o} and their pixels, in one order.
struct TargetPoints {
  std::vector<Eigen::Vector3d> object;
  std::vector<Eigen::Vector2d> pixels;
};

/// The target's points among AprilTag detections (an image's, or a camera's features received over
/// LCM): an AprilTag target's tag (of its id, else the first) with its corners in ViSP's
/// getTagsPoints3D order, or an AprilGrid's tags at their places on the grid (at least 2). Object
/// points from the spec alone, so that every path from detections to a pose agrees bit for bit.
/// nullopt when the target is not among them; asv::InputError for a chessboard (not made of tags).
std::optional<TargetPoints> targetPoints(const TargetSpec& spec, const std::vector<TagDetection>& tags);

/// A search region [x0, x1) x [y0, y1) in pixels.
struct PixelRegion {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// The same for a stream of images: the AprilTag detector (whose decode tables cost far more to
/// build than a detection) is made once.
class TargetFinder {
 public:
  TargetFinder(const TargetSpec& spec, bool visp_compatible);
  ~TargetFinder();
  TargetFinder(const TargetFinder&) = delete;
  TargetFinder& operator=(const TargetFinder&) = delete;
  std::optional<TargetPose> find(const vpImage<unsigned char>& image, const vpCameraParameters& cam);
  /// With an asv camera (any lens model; estimateTargetPose's CameraModel form). Throws
  /// asv::InputError for --visp-compatible AprilTags with a lens model (ViSP's getPose has none).
  std::optional<TargetPose> find(const vpImage<unsigned char>& image, const CameraModel& cam);
  /// The points alone (nullopt if the target is not found), for a caller that estimates the pose
  /// itself; not for --visp-compatible AprilTags (ViSP's detector gives a pose, not asv's corners).
  std::optional<TargetPoints> points(const vpImage<unsigned char>& image);
  /// The same searched in `region` only (clamped to the image), pixels in the whole image's
  /// coordinates. A target cut by the region's edge is not found there (AprilTags within 3 px of it
  /// are dropped; a chessboard needs all its corners).
  std::optional<TargetPoints> points(const vpImage<unsigned char>& image, const PixelRegion& region);
  /// AprilTag and AprilGrid targets: every tag36h11 detected (in `region` only, if given), from
  /// which targetPoints() takes the target's. Throws asv::InputError for a chessboard.
  std::vector<TagDetection> tags(const vpImage<unsigned char>& image, const std::optional<PixelRegion>& region = std::nullopt);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  using Estimate = std::function<TargetPose(const std::vector<Eigen::Vector3d>&, const std::vector<Eigen::Vector2d>&)>;
  /// The target's points in the image, then `estimate` (ViSP's compatible AprilTag path aside).
  std::optional<TargetPose> findWith(const vpImage<unsigned char>& image, const Estimate& estimate);
};

}  // namespace asv
