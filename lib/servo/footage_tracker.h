// SPDX-License-Identifier: GPL-2.0-or-later
// A target tracked through real frames: found in each frame, its pose cMo estimated, its motion
// filtered by a Kalman filter in the camera frame (MotionFilter: cv is TargetFilter, the
// simulation's; ca, constant acceleration; imm, the two interacting),
// and each frame's pose predicted BEFORE the frame is used, one frame ahead and `ahead` frames
// ahead. The predictions are scored by the target's points projected from them against the points
// detected in the frame, beside the constant-position predictor (the previous frame's measured
// pose). docs/capture.md.
#pragma once

#include <deque>
#include <functional>
#include <optional>
#include <vector>

#include "camera/camera_model.h"
#include "capture/frame_source.h"
#include "servo/motion_filter.h"
#include "stereo/general_solution.h"
#include "vision/stream_finder.h"

namespace asv {

/// The filter's process noise for targets moved by hand or by a robot in view (accelerations of a
/// few m/s^2, turns of a few rad/s^2): the simulation's defaults (0.1 m s^-1.5, 0.2 rad s^-1.5) are
/// for conveyors, and on hand-held-like paths they predict no better than holding the last pose
/// (asv_bench_track: 0.99x against 0.17x at these values).
inline TargetFilterOptions footageMotion() {
  TargetFilterOptions o;
  o.acceleration_sigma_m_s2 = 2.0;
  o.angular_acceleration_sigma_rad_s2 = 6.0;
  return o;
}

/// The footage tracker's filter: `model` with footageMotion()'s noise for constant velocity (ca's
/// jerk at its default; asv_bench_track measures them on smooth and sharply turning paths).
inline MotionFilterOptions footageFilter(MotionModel model = MotionModel::ConstantVelocity) {
  MotionFilterOptions o;
  o.model = model;
  o.cv = footageMotion();
  // Hand-held motion is never quiet: the imm's constant-velocity model is cv's own (asv_bench_track:
  // with the quiet default, 0.2 m s^-1.5, the imm predicts its paths 2.5x worse than cv).
  o.quiet_acceleration_sigma_m_s2 = o.cv.acceleration_sigma_m_s2;
  o.quiet_angular_acceleration_sigma_rad_s2 = o.cv.angular_acceleration_sigma_rad_s2;
  return o;
}

struct FootageTrackerOptions {
  /// imm by default: on asv_bench_track's smooth and sharply turning paths it predicts best one and
  /// three frames ahead (cv, the simulation's TargetFilter, is --filter cv).
  MotionFilterOptions filter = footageFilter(MotionModel::Interacting);
  PoseCovariance measurement;  ///< the measured pose's covariance in {c}
  int ahead = 3;               ///< the second prediction's horizon (frames): the delay a loop bridges
  /// Each camera's frames searched first about where the target was (StreamFinder), the whole
  /// image when it is not there; false: every frame searched whole.
  bool region = true;
};

struct TrackedFrame {
  int index = 0;
  double t_s = 0.0;
  bool detected = false;
  bool stereo = false;  ///< the pose is the two cameras' (stereoTargetPose), not camera 1's alone
  std::optional<Pose> cMo, cMo_filtered, cMo_predicted, cMo_predicted_ahead;
  double reprojection_rms_px = 0.0;
  /// Mean distance (px) between the detected points and the points projected from the pose
  /// predicted from the frames before (nullopt without a detection or a prediction).
  std::optional<double> prediction_error_px, ahead_error_px, constant_position_error_px;
  /// Camera 1's search region (nullopt: the whole image was searched at once) and whether the
  /// target was found in it.
  std::optional<PixelRegion> region;
  bool found_in_region = false;
  /// After the frame: the probability of the filter's constant-acceleration model (imm; ca 1, cv 0).
  double acceleration_probability = 0.0;
  /// For drawing: camera 1's detected points, and the same points projected from cMo_predicted.
  std::vector<Eigen::Vector2d> detected_px, predicted_px;
};

struct TrackSummary {
  MotionModel filter = MotionModel::Interacting;
  int frames = 0, detected = 0, skipped = 0;
  int scored = 0;  ///< frames with a detection and both a prediction and a previous measurement
  double prediction_median_px = 0, prediction_rms_px = 0;
  double ahead_median_px = 0;
  double constant_position_median_px = 0;
  int region_searches = 0, found_in_region = 0;  ///< frames searched first in a region, and found there
  /// prediction_median_px / constant_position_median_px over the same frames (below 1: the filter
  /// predicts better than holding the last pose).
  double ratio = 0;
};

class FootageTracker {
 public:
  /// Throws asv::InputError for a non-positive horizon.
  FootageTracker(const TargetSpec& target, const CameraModel& camera, const FootageTrackerOptions& options = {});
  /// Two cameras: the poses are camera 1's (c1Mo), from both images where both see the target
  /// (stereoTargetPose on the points they share), else from camera 1's alone.
  FootageTracker(const TargetSpec& target, const StereoRig& rig, const FootageTrackerOptions& options = {});
  /// One frame: predicts, finds the target, scores the prediction, then updates the filter.
  /// Throws asv::InputError for a frame of another size than the camera's.
  TrackedFrame track(const CapturedFrame& frame);
  /// A pair of frames of the rig's cameras (taken at frame1's time); scored in camera 1. Throws
  /// asv::InputError without a rig or for frames of other sizes than the cameras'.
  TrackedFrame track(const CapturedFrame& frame1, const CapturedFrame& frame2);
  /// The target's points already found in a frame (camera 1's; camera 2's only with a rig): what
  /// track() does after detection, for points that come from elsewhere (a camera's features over
  /// LCM). Throws asv::InputError for camera 2's points without a rig.
  TrackedFrame trackPoints(int index, double t_s, const std::optional<TargetPoints>& p1, const std::optional<TargetPoints>& p2 = std::nullopt);
  bool stereo() const { return rig_.has_value(); }
  /// Over the frames tracked so far; `skipped` is the source's count.
  TrackSummary summary(int skipped) const;

 private:
  std::optional<double> meanError(const Pose& cMo, const TargetPoints& detected) const;
  /// The frame's record with the predictions made before it is used.
  TrackedFrame predicted(int index, double t_s) const;
  /// trackPoints(); `searched`: the points come from this tracker's own finders, whose search
  /// region of camera 1's frame the record notes.
  TrackedFrame trackFound(int index, double t_s, const std::optional<TargetPoints>& p1, const std::optional<TargetPoints>& p2, bool searched);
  /// Scores the predictions against `points` (camera 1's), updates the filter and keeps the record.
  TrackedFrame finish(TrackedFrame out, const std::optional<TargetPoints>& points);
  /// The pose from both cameras' points (those they share), into `out` (not detected if none).
  void stereoPose(const TargetPoints& p1, const TargetPoints& p2, TrackedFrame& out) const;
  /// The pose from camera 1's points alone, into `out` (not detected if the points give none).
  void monoPose(const TargetPoints& points, TrackedFrame& out) const;
  CameraModel camera_;
  std::optional<StereoRig> rig_;
  FootageTrackerOptions options_;
  StreamFinder finder1_, finder2_;
  MotionFilter filter_;
  std::deque<MotionFilter> history_;  // the filter after each of the last `ahead` frames
  std::optional<Pose> last_measured_;
  std::vector<TrackedFrame> frames_;
};

using FrameCallback = std::function<void(const CapturedFrame&, const TrackedFrame&)>;

/// What `asv track` and asv.track run: a source with one camera file, or two sources with a rig.
struct FootageRequest {
  std::string source, camera;  ///< one camera: its frames and its camera file
  std::string source2, rig;    ///< two cameras: the second's frames and the rig file (camera unset)
  std::string target;          ///< parseTargetSpec's text
  FootageTrackerOptions options;
  double max_skew_s = 0.010;   ///< two sources: frames further apart are not paired
  /// Called with each frame (camera 1's) once it is tracked, e.g. to draw it.
  FrameCallback on_frame;
};

/// The run: every frame tracked, the summary, and the sources (their skipped frames, clocks, the
/// unpaired counts).
struct FootageRun {
  std::vector<TrackedFrame> frames;
  TrackSummary summary;
  std::unique_ptr<FrameSource> source;   ///< one camera
  std::optional<StereoFrameSource> pairs;  ///< two cameras
  const FrameSource& first() const { return pairs ? pairs->source(1) : *source; }
};

/// Opens the sources and files of `request` and tracks every frame. Throws asv::InputError for a
/// request that names both or neither of camera and source2 + rig, and as the sources, files and
/// tracker do.
FootageRun runFootage(const FootageRequest& request);

/// Every frame of `source` through `tracker`, in order, each handed to `on_frame` if set.
std::vector<TrackedFrame> trackAll(FootageTracker& tracker, FrameSource& source, const FrameCallback& on_frame = {});
/// Every pair of `source` (a tracker made with the rig).
std::vector<TrackedFrame> trackAll(FootageTracker& tracker, StereoFrameSource& source, const FrameCallback& on_frame = {});

}  // namespace asv
