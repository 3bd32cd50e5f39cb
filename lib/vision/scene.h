// SPDX-License-Identifier: GPL-2.0-or-later
// A camera's view of a realistic scene: the target tag lying on a textured plane (a mosaic of real
// photographs tiled mirror-wise without end), other tags of the same family on that plane
// (distractors), lit by a smooth gradient across the plane, darkened by the lens's vignetting, with
// an exposure that drifts over time and sensor noise. Everything drawn is coplanar with the target
// (z = 0 of the target frame {o}), so each pixel's ray meets it through one homography.
//
// It renders any rectangle of the image, at full resolution or binned (downscale d: each output
// pixel stands for a d x d block, the average of the frame's s x s samples spread over it, d / s px
// apart, s = 1 the block's centre alone; the noise is that of the d x d average), and the pixels of
// a rectangle are exactly those of the whole image's render: the noise is a function of the pixel
// and the frame's seed, not of the order in which pixels are drawn. The camera loop draws only
// what the detector reads.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>
#include <visp3/core/vpImage.h>

#include "camera/camera_model.h"
#include "geometry/pose.h"
#include "vision/pixel_mask.h"

namespace asv {

/// Another tag lying on the target's plane: centre and yaw (about z of {o}) in the target frame.
struct SceneTag {
  int id = 1;                                       ///< tag36h11 id (may equal the target's)
  double size_m = 0.05;                             ///< black square side
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();  ///< in {o}
  double yaw_rad = 0.0;
};

struct SceneOptions {
  /// Background photographs (8-bit gray), laid side by side `mosaic_cols` to a row into one mosaic
  /// that covers the plane (mirrored at its edges, so there is no seam); empty: a uniform field of
  /// `background_gray`.
  std::vector<vpImage<unsigned char>> photos;
  int mosaic_cols = 4;
  double texel_m = 5e-4;                        ///< size of one photo pixel on the plane
  Eigen::Vector2d mosaic_offset_m = Eigen::Vector2d::Zero();  ///< where the mosaic's centre lies in {o}
  unsigned char background_gray = 128;
  /// Lighting: the gain 1 + gradient_per_m * (p . direction) at plane point p (clamped to 0.1..3).
  double gradient_per_m = 0.0;
  double gradient_direction_rad = 0.0;          ///< the direction in {o}'s x-y plane
  /// Vignetting: the gain 1 - vignetting * (1 - cos^4 theta), theta the ray's angle off the optical
  /// axis (0: none, 1: the full natural cos^4 falloff).
  double vignetting = 0.0;
  /// Exposure over time: the gain 1 + exposure_amplitude * sin(2 pi t / exposure_period_s).
  double exposure_amplitude = 0.0;
  double exposure_period_s = 4.0;
  std::vector<SceneTag> distractors;
};

/// Throws asv::InputError naming the field for a value out of range (a negative texel, a tag id
/// outside 36h11, distractor sizes <= 0, photos of different sizes...).
void checkSceneOptions(const SceneOptions& options);

/// Loads 8-bit gray photographs (PNG, PGM, JPEG); throws asv::InputError naming a file that is
/// missing or unreadable.
std::vector<vpImage<unsigned char>> loadScenePhotos(const std::vector<std::string>& files);

/// What to draw of one frame.
struct SceneFrame {
  std::vector<Pose> cMo;        ///< the exposure's time samples (one: no motion blur), trapezoid weights
  double time_s = 0.0;          ///< when it is exposed (the exposure drift)
  std::uint64_t seed = 1;       ///< picks the frame's noise
  double noise_sigma = 0.0;     ///< gray levels
  double blur_sigma_px = 0.0;   ///< optical blur (full-resolution px)
  double exposure = 1.0;        ///< a constant gain on top of the drift
  int supersample = 1;          ///< s x s samples per output pixel (1..4)
};

class SceneRenderer {
 public:
  /// The target tag36h11 `target_id` of black square `target_size_m` at the origin of {o}.
  /// Throws asv::InputError for bad options (checkSceneOptions) or a camera without an image size.
  SceneRenderer(const CameraModel& camera, int target_id, double target_size_m, const SceneOptions& options);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  /// Draws the rectangle [x0, x1) x [y0, y1) of the image binned by `downscale` (1..8; the image is
  /// then ceil(W / d) x ceil(H / d) and the rectangle is in its pixels) into `image`, which is
  /// resized to that image when its size differs (the pixels outside the rectangle are then 0, and
  /// are left alone otherwise). The rectangle is clamped to the image. Throws asv::InputError for
  /// options out of range.
  void render(const SceneFrame& frame, int downscale, int x0, int y0, int x1, int y1, vpImage<unsigned char>& image) const;
  /// The whole image.
  vpImage<unsigned char> render(const SceneFrame& frame, int downscale = 1) const;
  /// Draws exactly the pixels of `mask` at full resolution into `image` (resized to the camera's
  /// image when its size differs, the other pixels then 0, else left alone): byte for byte what
  /// render() draws there. Only for frames whose pixels do not depend on their neighbours: throws
  /// asv::InputError for optical blur or supersampling (render a rectangle instead).
  void renderPixels(const SceneFrame& frame, const PixelMask& mask, vpImage<unsigned char>& image) const;

  const CameraModel& camera() const { return camera_; }
  /// The corners of every tag drawn (target first, then the distractors in order) in {o}, ViSP's
  /// getTagsPoints3D order.
  std::vector<std::vector<Eigen::Vector3d>> tagCorners() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  CameraModel camera_;
  // Both renders: the rectangle's (mask null) or the mask's pixels (downscale 1).
  void draw(const SceneFrame& frame, int downscale, int x0, int y0, int x1, int y1, const PixelMask* mask, vpImage<unsigned char>& image) const;
};

}  // namespace asv
