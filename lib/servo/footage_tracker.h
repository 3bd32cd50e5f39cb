// SPDX-License-Identifier: GPL-2.0-or-later
// A target tracked through real frames: found in each frame, its pose cMo estimated, its motion
// filtered by the tracker's Kalman filter (TargetFilter, the simulation's, in the camera frame),
// and each frame's pose predicted BEFORE the frame is used, one frame ahead and `ahead` frames
// ahead. The predictions are scored by the target's points projected from them against the points
// detected in the frame, beside the constant-position predictor (the previous frame's measured
// pose). docs/capture.md.
#pragma once

#include <deque>
#include <optional>
#include <vector>

#include "camera/camera_model.h"
#include "capture/frame_source.h"
#include "servo/target_filter.h"
#include "vision/target_finder.h"

namespace asv {

struct FootageTrackerOptions {
  TargetFilterOptions filter;
  PoseCovariance measurement;  ///< the measured pose's covariance in {c}
  int ahead = 3;               ///< the second prediction's horizon (frames): the delay a loop bridges
};

struct TrackedFrame {
  int index = 0;
  double t_s = 0.0;
  bool detected = false;
  std::optional<Pose> cMo, cMo_filtered, cMo_predicted, cMo_predicted_ahead;
  double reprojection_rms_px = 0.0;
  /// Mean distance (px) between the detected points and the points projected from the pose
  /// predicted from the frames before (nullopt without a detection or a prediction).
  std::optional<double> prediction_error_px, ahead_error_px, constant_position_error_px;
};

struct TrackSummary {
  int frames = 0, detected = 0, skipped = 0;
  int scored = 0;  ///< frames with a detection and both a prediction and a previous measurement
  double prediction_median_px = 0, prediction_rms_px = 0;
  double ahead_median_px = 0;
  double constant_position_median_px = 0;
  /// prediction_median_px / constant_position_median_px over the same frames (below 1: the filter
  /// predicts better than holding the last pose).
  double ratio = 0;
};

class FootageTracker {
 public:
  /// Throws asv::InputError for a non-positive horizon.
  FootageTracker(const TargetSpec& target, const CameraModel& camera, const FootageTrackerOptions& options = {});
  /// One frame: predicts, finds the target, scores the prediction, then updates the filter.
  /// Throws asv::InputError for a frame of another size than the camera's.
  TrackedFrame track(const CapturedFrame& frame);
  /// Over the frames tracked so far; `skipped` is the source's count.
  TrackSummary summary(int skipped) const;

 private:
  std::optional<double> meanError(const Pose& cMo, const TargetPoints& detected) const;
  CameraModel camera_;
  FootageTrackerOptions options_;
  TargetFinder finder_;
  TargetFilter filter_;
  std::deque<TargetFilter> history_;  // the filter after each of the last `ahead` frames
  std::optional<Pose> last_measured_;
  std::vector<TrackedFrame> frames_;
};

}  // namespace asv
