// SPDX-License-Identifier: GPL-2.0-or-later
// The simulated stereo camera of the servo loop: both hand-mounted cameras render the scene with the
// TRUE rig and detect the tags (the servo loop's camera, lib/servo/components.h, on a real rig).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <visp3/core/vpImage.h>

#include "camera/camera_model.h"
#include "geometry/pose.h"
#include "servo/components.h"
#include "vision/detector.h"
#include "vision/renderer.h"
#include "vision/scene.h"

namespace asv {

/// The scene as the renderer sees it: cameras, TRUE hand-eye rig and the tag in the robot base.
struct SceneSpec {
  CameraModel camera1, camera2;
  Pose eMc1_true, eMc2_true;
  int tag_id = 0;
  double tag_size_m = 0.1;
  Pose rMo;
  RenderOptions render;
  double detector_decimate = 2.0;
  double detector_quad_sigma = 0.0;  ///< see AprilTagDetector (0.8 for noisy images)
  /// The realistic scene (background photographs, lighting, distractor tags: vision/scene.h); off,
  /// the tag alone on a uniform field (TagRenderer). On, each frame draws only what its detector
  /// reads unless whole frames are asked for (StereoCameraSim::setWholeFrames).
  bool realistic = false;
  /// Realistic scene: a region where the last two frames predict the tags is drawn as only the
  /// pixels the detector reads there (addAprilTagReads), and drawn again whole whenever the
  /// detector finds other than predicted, so the detections are the whole region's. False: every
  /// region drawn whole.
  bool sparse_regions = true;
  /// Realistic scene: every survey_period-th frame (frames N - 1, 2N - 1, ...) a camera also looks
  /// over its whole image, binned, for tags of the target's id it does not follow yet: one coming
  /// into view is noticed within N frames. Each survey costs a whole-image pass (10-14 ms on the
  /// realistic scene's textured 320 x 256 binned image). >= 1.
  int survey_period = 16;
  SceneOptions scene;
  double frame_period_s = 1.0 / 30;  ///< frame k is exposed at k * frame_period_s unless told otherwise
  TargetSpec tagSpec() const;         ///< the tag as the detector looks for it (tag36h11 of tag_size_m)
};

/// Both hand-mounted cameras: render the tag at the arm's pose, detect it (the two cameras on two threads).
class StereoCameraSim {
 public:
  explicit StereoCameraSim(const SceneSpec& scene);
  ~StereoCameraSim();
  StereoCameraSim(const StereoCameraSim&) = delete;
  StereoCameraSim& operator=(const StereoCameraSim&) = delete;

  struct Frame {
    vpImage<unsigned char> image1, image2;
    CameraFeatures features1, features2;
    Pose c1Mo_true, c2Mo_true;
    /// Time the renders took (the simulated exposure): the image exists this long after capture
    /// starts. Realistic scene: the camera that drew longest, its regions' times added whichever
    /// core drew them (two drawn at once count twice: an upper bound).
    double render_s = 0;
    double detect_s = 0;  ///< time of the detections, the camera that took longest (added up likewise)
    /// False (realistic scene): only the regions the detectors read were drawn, into the camera's
    /// own canvas, and the image is empty; drawWhole() draws it.
    bool whole1 = true, whole2 = true;
  };
  /// Renders (seeded by the frame number) and detects both cameras; `occluded` blanks the tag. Each
  /// camera looks for the tag first around where it saw it in the previous frame (tracking).
  Frame capture(const Pose& rMe, std::int64_t frame, bool occluded = false);
  /// The shutter open while the hand moves from rMe_open to rMe_close and the target from rMo_open to
  /// rMo_close (a moving target: scene().rMo is then unused). With `motion_blur` the image is the
  /// exposure's time average (TagRenderer's motion blur); without, the pose at mid-exposure. The
  /// true poses of the frame are those at mid-exposure.
  struct Exposure {
    Pose rMe_open, rMe_close, rMo_open, rMo_close;
    double t_open_s = NAN;  ///< when the shutter opens (the scene's exposure drift); NaN: frame * frame_period_s
    /// Active cameras: the TRUE camera poses on the hand during this exposure (scene().eMci_true if empty).
    std::optional<Pose> eMc1_true{}, eMc2_true{};
  };
  Frame capture(const Exposure& exposure, std::int64_t frame, bool occluded, bool motion_blur);
  /// After a capture (and after its features went out): for a camera that has not seen the tag for
  /// a while, search `frame`'s whole image at the full decimation, for a tag too small for
  /// capture's coarse pass; the next capture then tracks it. True if it found one.
  bool reacquire(const Frame& frame);
  /// Renders and detects once at `rMe`, then forgets the tag's whereabouts: a camera that has run
  /// before its first frame (buffers allocated, code paged in), as a driver started ahead of the
  /// loop. The next capture behaves as the first would, only without the cold-start cost.
  void warmUp(const Pose& rMe);
  /// Realistic scene: draw every frame whole (for a viewer or a log of images) instead of only the
  /// regions the detectors read; the features are the same either way. No effect otherwise.
  void setWholeFrames(bool whole) { whole_frames_ = whole; }
  /// Draws a frame's images whole, as capture() with whole frames would have (same seed, same
  /// poses); the features are not recomputed.
  void drawWhole(const Exposure& exposure, std::int64_t frame, bool occluded, bool motion_blur, Frame& f) const;
  const SceneSpec& scene() const { return scene_; }
  /// Realistic scene, both cameras since construction: the regions drawn as the pixels the
  /// detector reads (the tags where the last two frames predicted them), and of those, the ones
  /// drawn again whole because the detector found other than predicted.
  struct SparseCounts {
    long regions = 0, redrawn = 0;
  };
  SparseCounts sparseCounts() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  SceneSpec scene_;
  bool whole_frames_ = false;
  /// capture() of the realistic scene, not occluded: adds each camera's render and detection
  /// time (s) to render_s[camera - 1] and detect_s[camera - 1].
  void captureScene(const Exposure& x, std::int64_t frame, bool motion_blur, Frame& f, double render_s[2], double detect_s[2]);
};

}  // namespace asv
