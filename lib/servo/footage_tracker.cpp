// SPDX-License-Identifier: GPL-2.0-or-later
#include "servo/footage_tracker.h"

#include <algorithm>
#include <cmath>

#include "geometry/error.h"
#include "vision/target_pose.h"

namespace asv {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

}  // namespace

FootageTracker::FootageTracker(const TargetSpec& target, const CameraModel& camera, const FootageTrackerOptions& options)
    : camera_(camera), options_(options), finder_(target, false), filter_(options.filter) {
  if (options.ahead < 1) throw InputError("tracker: ahead = " + std::to_string(options.ahead) + " frames (expected >= 1)");
}

std::optional<double> FootageTracker::meanError(const Pose& cMo, const TargetPoints& detected) const {
  double sum = 0.0;
  for (std::size_t i = 0; i < detected.object.size(); ++i) {
    Eigen::Vector2d uv;
    if (!camera_.project(cMo.act(detected.object[i]), uv)) return std::nullopt;  // behind the camera
    sum += (uv - detected.pixels[i]).norm();
  }
  return sum / static_cast<double>(detected.object.size());
}

TrackedFrame FootageTracker::track(const CapturedFrame& frame) {
  if (static_cast<int>(frame.image.getWidth()) != camera_.width() || static_cast<int>(frame.image.getHeight()) != camera_.height()) {
    throw InputError("frame " + std::to_string(frame.index) + " is " + std::to_string(frame.image.getWidth()) + "x" +
                     std::to_string(frame.image.getHeight()) + " but the camera was calibrated at " + std::to_string(camera_.width()) + "x" +
                     std::to_string(camera_.height()));
  }
  TrackedFrame out;
  out.index = frame.index;
  out.t_s = frame.t_s;
  // The predictions first, from the frames before this one only.
  const bool have_history = history_.size() == static_cast<std::size_t>(options_.ahead);
  if (filter_.initialized() && frame.t_s >= filter_.state().t) out.cMo_predicted = filter_.predict(frame.t_s).rMo;
  if (have_history && history_.front().initialized() && frame.t_s >= history_.front().state().t) {
    out.cMo_predicted_ahead = history_.front().predict(frame.t_s).rMo;
  }
  const std::optional<TargetPoints> points = finder_.points(frame.image);
  if (points) {
    try {
      const TargetPose measured = estimateTargetPose(points->object, points->pixels, camera_);
      out.detected = true;
      out.cMo = measured.cMo;
      out.reprojection_rms_px = measured.reprojection_rms_px;
    } catch (const DegenerateError&) {
      out.detected = false;  // points found but no pose from them: as not seen
    }
  }
  if (out.detected) {
    if (out.cMo_predicted) out.prediction_error_px = meanError(*out.cMo_predicted, *points);
    if (out.cMo_predicted_ahead) out.ahead_error_px = meanError(*out.cMo_predicted_ahead, *points);
    if (last_measured_) out.constant_position_error_px = meanError(*last_measured_, *points);
    // Frames come in time order; a repeated time (a duplicated frame) is not a measurement.
    if (!filter_.initialized() || frame.t_s > filter_.state().t) filter_.update(frame.t_s, *out.cMo, options_.measurement);
    last_measured_ = out.cMo;
  }
  if (filter_.initialized()) out.cMo_filtered = filter_.predict(std::max(frame.t_s, filter_.state().t)).rMo;
  history_.push_back(filter_);
  if (history_.size() > static_cast<std::size_t>(options_.ahead)) history_.pop_front();
  frames_.push_back(out);
  return out;
}

TrackSummary FootageTracker::summary(int skipped) const {
  TrackSummary s;
  s.frames = static_cast<int>(frames_.size());
  s.skipped = skipped;
  std::vector<double> predicted, held, ahead;
  double sum2 = 0.0;
  for (const TrackedFrame& f : frames_) {
    s.detected += f.detected ? 1 : 0;
    if (f.ahead_error_px) ahead.push_back(*f.ahead_error_px);
    if (!f.prediction_error_px || !f.constant_position_error_px) continue;
    predicted.push_back(*f.prediction_error_px);
    held.push_back(*f.constant_position_error_px);
    sum2 += *f.prediction_error_px * *f.prediction_error_px;
  }
  s.scored = static_cast<int>(predicted.size());
  if (s.scored == 0) return s;
  s.prediction_median_px = median(predicted);
  s.prediction_rms_px = std::sqrt(sum2 / s.scored);
  s.constant_position_median_px = median(held);
  s.ahead_median_px = median(ahead);
  s.ratio = s.constant_position_median_px > 0 ? s.prediction_median_px / s.constant_position_median_px : 0.0;
  return s;
}

}  // namespace asv
