// SPDX-License-Identifier: GPL-2.0-or-later
#include "servo/footage_tracker.h"

#include <algorithm>
#include <cmath>

#include "geometry/error.h"
#include "camera/camera_io.h"
#include "stereo/rig_io.h"
#include "stereo/target_pose_stereo.h"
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

void checkSize(const CapturedFrame& f, const CameraModel& c, const std::string& which) {
  if (static_cast<int>(f.image.getWidth()) != c.width() || static_cast<int>(f.image.getHeight()) != c.height()) {
    throw InputError("frame " + std::to_string(f.index) + " is " + std::to_string(f.image.getWidth()) + "x" + std::to_string(f.image.getHeight()) +
                     " but " + which + " was calibrated at " + std::to_string(c.width()) + "x" + std::to_string(c.height()));
  }
}

}  // namespace

FootageTracker::FootageTracker(const TargetSpec& target, const CameraModel& camera, const FootageTrackerOptions& options)
    : camera_(camera), options_(options), finder1_(target, options.region), finder2_(target, options.region), filter_(options.filter) {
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

FootageTracker::FootageTracker(const TargetSpec& target, const StereoRig& rig, const FootageTrackerOptions& options)
    : FootageTracker(target, rig.camera1(), options) {
  rig_ = rig;
}

TrackedFrame FootageTracker::predicted(int index, double t_s) const {
  TrackedFrame out;
  out.index = index;
  out.t_s = t_s;
  if (filter_.initialized() && t_s >= filter_.time()) out.cMo_predicted = filter_.predict(t_s);
  const bool have_history = history_.size() == static_cast<std::size_t>(options_.ahead);
  if (have_history && history_.front().initialized() && t_s >= history_.front().time()) {
    out.cMo_predicted_ahead = history_.front().predict(t_s);
  }
  return out;
}

void FootageTracker::monoPose(const TargetPoints& points, TrackedFrame& out) const {
  try {
    const TargetPose measured = estimateTargetPose(points.object, points.pixels, camera_);
    out.detected = true;
    out.cMo = measured.cMo;
    out.reprojection_rms_px = measured.reprojection_rms_px;
  } catch (const DegenerateError&) {
    out.detected = false;  // points found but no pose from them: as not seen
  }
}

TrackedFrame FootageTracker::track(const CapturedFrame& frame) {
  checkSize(frame, camera_, "the camera");
  const std::optional<TargetPoints> p = finder1_.next(frame.image);
  return trackFound(frame.index, frame.t_s, p, std::nullopt, true);
}

TrackedFrame FootageTracker::track(const CapturedFrame& frame1, const CapturedFrame& frame2) {
  if (!rig_) throw InputError("tracker: a pair of frames needs a tracker made with a stereo rig");
  checkSize(frame1, rig_->camera1(), "camera 1");
  checkSize(frame2, rig_->camera2(), "camera 2");
  const std::optional<TargetPoints> p1 = finder1_.next(frame1.image);
  const std::optional<TargetPoints> p2 = finder2_.next(frame2.image);
  return trackFound(frame1.index, frame1.t_s, p1, p2, true);
}

TrackedFrame FootageTracker::trackPoints(int index, double t_s, const std::optional<TargetPoints>& p1, const std::optional<TargetPoints>& p2) {
  return trackFound(index, t_s, p1, p2, false);
}

TrackedFrame FootageTracker::trackFound(int index, double t_s, const std::optional<TargetPoints>& p1, const std::optional<TargetPoints>& p2,
                                        bool searched) {
  if (p2 && !rig_) throw InputError("tracker: camera 2's points need a tracker made with a stereo rig");
  TrackedFrame out = predicted(index, t_s);
  if (searched) {
    out.region = finder1_.region();
    out.found_in_region = finder1_.foundInRegion();
  }
  if (p1 && p2) stereoPose(*p1, *p2, out);
  if (!out.detected && p1) monoPose(*p1, out);
  return finish(std::move(out), p1);
}

void FootageTracker::stereoPose(const TargetPoints& p1, const TargetPoints& p2, TrackedFrame& out) const {
  // The points both cameras found (an AprilGrid's tags may differ), matched by their place on the target.
  std::vector<Eigen::Vector3d> object;
  std::vector<Eigen::Vector2d> px1, px2;
  for (std::size_t i = 0; i < p1.object.size(); ++i) {
    const auto j = std::find(p2.object.begin(), p2.object.end(), p1.object[i]);
    if (j == p2.object.end()) continue;
    object.push_back(p1.object[i]);
    px1.push_back(p1.pixels[i]);
    px2.push_back(p2.pixels[static_cast<std::size_t>(j - p2.object.begin())]);
  }
  try {
    const StereoTargetPose s = stereoTargetPose(*rig_, object, px1, px2);
    out.detected = out.stereo = true;
    out.cMo = s.c1Mo;
    out.reprojection_rms_px = s.reprojection_rms_px;
  } catch (const DegenerateError&) {
    out.detected = false;
  }
}

TrackedFrame FootageTracker::finish(TrackedFrame out, const std::optional<TargetPoints>& points) {
  if (points) {
    out.detected_px = points->pixels;
    for (const Eigen::Vector3d& X : out.cMo_predicted ? points->object : std::vector<Eigen::Vector3d>()) {
      Eigen::Vector2d uv;
      if (camera_.project(out.cMo_predicted->act(X), uv)) out.predicted_px.push_back(uv);
    }
  }
  if (out.detected && points) {
    if (out.cMo_predicted) out.prediction_error_px = meanError(*out.cMo_predicted, *points);
    if (out.cMo_predicted_ahead) out.ahead_error_px = meanError(*out.cMo_predicted_ahead, *points);
    if (last_measured_) out.constant_position_error_px = meanError(*last_measured_, *points);
  }
  if (out.detected) {
    // Frames come in time order; a repeated time (a duplicated frame) is not a measurement.
    if (!filter_.initialized() || out.t_s > filter_.time()) filter_.update(out.t_s, *out.cMo, options_.measurement);
    last_measured_ = out.cMo;
  }
  if (filter_.initialized()) out.cMo_filtered = filter_.predict(std::max(out.t_s, filter_.time()));
  out.acceleration_probability = filter_.accelerationProbability();
  history_.push_back(filter_);
  if (history_.size() > static_cast<std::size_t>(options_.ahead)) history_.pop_front();
  frames_.push_back(out);
  return out;
}

TrackSummary FootageTracker::summary(int skipped) const {
  TrackSummary s;
  s.filter = options_.filter.model;
  s.frames = static_cast<int>(frames_.size());
  s.skipped = skipped;
  std::vector<double> predicted, held, ahead;
  double sum2 = 0.0;
  for (const TrackedFrame& f : frames_) {
    s.detected += f.detected ? 1 : 0;
    s.region_searches += f.region ? 1 : 0;
    s.found_in_region += f.found_in_region ? 1 : 0;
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

std::vector<TrackedFrame> trackAll(FootageTracker& tracker, FrameSource& source, const FrameCallback& on_frame) {
  std::vector<TrackedFrame> out;
  while (std::optional<CapturedFrame> f = source.next()) {
    out.push_back(tracker.track(*f));
    if (on_frame) on_frame(*f, out.back());
  }
  return out;
}

std::vector<TrackedFrame> trackAll(FootageTracker& tracker, StereoFrameSource& source, const FrameCallback& on_frame) {
  std::vector<TrackedFrame> out;
  while (std::optional<StereoFrameSource::Pair> p = source.next()) {
    out.push_back(tracker.track(p->first, p->second));
    if (on_frame) on_frame(p->first, out.back());
  }
  return out;
}

FootageRun runFootage(const FootageRequest& r) {
  if (r.source2.empty() != r.rig.empty()) throw InputError("source2 and rig go together (the rig's second camera and its frames)");
  if (r.source2.empty() == r.camera.empty()) throw InputError("give a camera file for one camera, or source2 with a rig for two (not both)");
  const TargetSpec target = parseTargetSpec(r.target);
  FootageRun run;
  run.source = openFrameSource(r.source);
  if (r.rig.empty()) {
    FootageTracker tracker(target, readCamera(r.camera), r.options);
    run.frames = trackAll(tracker, *run.source, r.on_frame);
    run.summary = tracker.summary(static_cast<int>(run.source->skipped().size()));
  } else {
    FootageTracker tracker(target, loadRig(r.rig).rig, r.options);
    run.pairs.emplace(std::move(run.source), openFrameSource(r.source2), r.max_skew_s);
    run.frames = trackAll(tracker, *run.pairs, r.on_frame);
    run.summary = tracker.summary(static_cast<int>(run.pairs->source(1).skipped().size()));
  }
  return run;
}

}  // namespace asv
