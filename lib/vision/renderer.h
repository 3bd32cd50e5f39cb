// SPDX-License-Identifier: GPL-2.0-or-later
// Renders an AprilTag 36h11 (bitmap from libapriltag's family, with its white border) seen by a
// CameraModel at cMo - directly (ray / plane homography and a bilinear texture lookup per pixel)
// or, as the reference, through vpImageSimulator - with supersampled anti-aliasing (render at s x s and
// area-average), the paper's radial distortion k (remap of the pinhole render), exposure, Gaussian
// blur and noise; motion blur as the time average of renders along the target's motion during the
// exposure. Seeded and deterministic. The tag frame is ViSP's (getTagsPoints3D): the black
// square's corners at (+-size/2, +-size/2, 0), z out of the printed face (a camera sees the tag
// when its z axis points along -z of the tag).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>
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
  /// With motion blur the reference averages one vpImageSimulator render per time sample.
  bool reference_simulator = false;
  /// Motion blur (the two-pose render): the most the tag's image may move between consecutive time
  /// samples (px), > 0. At half a pixel every output pixel's area average spans two shifted copies,
  /// which turns their staircase into the continuous smear's linear ramp.
  double motion_step_px = 0.5;
  /// Motion blur: at most this many time samples (1..64); a longer motion is sampled more coarsely.
  int motion_samples_max = 16;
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

  /// Motion blur: the shutter is open while the target moves from cMo_open to cMo_close (the poses at
  /// the start and the end of the exposure). The image is the time average of the renders at poses
  /// interpolated between the two (translation linearly, rotation by slerp), with enough time samples
  /// that consecutive samples move the tag's image by at most `RenderOptions::motion_step_px`
  /// (default 0.5 px), capped at `RenderOptions::motion_samples_max` (default 16). Equal poses
  /// (or an image motion below motion_step_px) cost exactly one render and give exactly render(camera, cMo_open, options).
  /// The samples are motionSamples(), both ends included; the average is the trapezoid rule of the
  /// time integral (the two end samples weigh half as much as the others), so the smear spans exactly
  /// the image motion, N px for a motion of N px. Supersampling, exposure,
  /// Gaussian blur and noise apply once, to the average; the reference path (reference_simulator)
  /// averages one vpImageSimulator render per sample. Throws asv::InputError as render() does, and
  /// for motion options out of range (the message names the field).
  vpImage<unsigned char> render(const CameraModel& camera, const Pose& cMo_open, const Pose& cMo_close, const RenderOptions& options = {}) const;

  /// The time samples the motion-blurred render averages, in time order: cMo_open first, cMo_close
  /// last, evenly spaced in time. Their number: the largest image displacement d (px) of the texture's
  /// 4 corners (the outer edge of what is drawn) between cMo_open and cMo_close gives
  /// ceil(d / motion_step_px) + 1 when d > motion_step_px, else 1 (just cMo_open); at most
  /// motion_samples_max, which is also used when a corner does not project at either end (behind the
  /// camera). Throws asv::InputError for motion options out of range.
  std::vector<Pose> motionSamples(const CameraModel& camera, const Pose& cMo_open, const Pose& cMo_close, const RenderOptions& options = {}) const;

  /// The black-square corners in the target frame (a grid: tag after tag, 4 each, in id order).
  const std::vector<Eigen::Vector3d>& corners() const { return corners_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<Eigen::Vector3d> corners_;
};

}  // namespace asv
