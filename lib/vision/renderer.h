// SPDX-License-Identifier: GPL-2.0-or-later
// Renders an AprilTag 36h11 (bitmap from libapriltag's family, with its white border) seen by a
// CameraModel at cMo - directly (ray / plane homography and a bilinear texture lookup per pixel)
// or, as the reference, through vpImageSimulator - with supersampled anti-aliasing (render at s x s and
// area-average), the paper's radial distortion k (remap of the pinhole render), exposure, Gaussian
// blur and noise. Seeded and deterministic. The tag frame is ViSP's (getTagsPoints3D): the black
// square's corners at (+-size/2, +-size/2, 0), z out of the printed face (a camera sees the tag
// when its z axis points along -z of the tag).
#pragma once

#include <cstdint>
#include <memory>
#include <visp3/core/vpImage.h>

#include "camera/camera_model.h"
#include "geometry/pose.h"
#include "vision/target.h"

namespace asv {

struct RenderOptions {
  int supersample = 2;              ///< 1 (no anti-aliasing) to 4
  double noise_sigma = 0.0;         ///< gray levels
  double blur_sigma_px = 0.0;       ///< Gaussian blur (px) after rendering; 0: none
  double exposure = 1.0;            ///< multiplies the gray levels (saturated at 255)
  unsigned char background = 128;   ///< gray level around the tag
  std::uint64_t seed = 1;
  /// false (default): each pixel's ray meets the target plane directly (homography, bilinear
  /// texture lookup, the distortion exact per pixel); true: vpImageSimulator renders the pinhole
  /// view and it is remapped - the reference the direct path is tested against.
  bool reference_simulator = false;
};

class TagRenderer {
 public:
  /// A single tag36h11 `id`, or an AprilGrid (ids 0 .. rows*cols-1, `id` unused). Throws
  /// asv::InputError for another target, an id outside the family, or a grid spacing that the
  /// texture cannot draw exactly.
  TagRenderer(const TargetSpec& spec, int id = 0);
  ~TagRenderer();
  TagRenderer(const TagRenderer&) = delete;
  TagRenderer& operator=(const TagRenderer&) = delete;

  /// Throws asv::InputError if the camera has no image size.
  vpImage<unsigned char> render(const CameraModel& camera, const Pose& cMo, const RenderOptions& options = {}) const;

  /// The black-square corners in the target frame (a grid: tag after tag, 4 each, in id order).
  const std::vector<Eigen::Vector3d>& corners() const { return corners_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<Eigen::Vector3d> corners_;
};

}  // namespace asv
