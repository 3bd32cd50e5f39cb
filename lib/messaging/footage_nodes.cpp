// SPDX-License-Identifier: GPL-2.0-or-later
// FootageCamerasNode and FootageEstimatorNode (footage_nodes.h).
#include "messaging/footage_nodes.h"

#include <cmath>

#include "camera/camera_io.h"
#include "geometry/error.h"
#include "messaging/node_detail.h"
#include "stereo/rig_io.h"
#include "vision/target_finder.h"

namespace asv::msg {

using detail::latencySince;

namespace {

void requireTags(const TargetSpec& target, const std::string& who) {
  if (target.kind == TargetSpec::Kind::Chessboard) {
    throw InputError(who + ": a chessboard target cannot travel as image_features_t (AprilTag corners); use an apriltag or aprilgrid target, "
                           "or asv track for a chessboard");
  }
}

CameraFeatures featuresOf(int camera, const CapturedFrame& frame, std::int64_t seq, StreamFinder& finder) {
  CameraFeatures f;
  f.camera = camera;
  f.frame = seq;
  f.width = static_cast<int>(frame.image.getWidth());
  f.height = static_cast<int>(frame.image.getHeight());
  f.detections = finder.nextTags(frame.image);
  return f;
}

}  // namespace

FootageCamerasNode::FootageCamerasNode(lcm::LCM& lcm, Channels ch, const FootageSources& s, bool images)
    : Node(lcm, std::move(ch)), images_(images) {
  const TargetSpec target = parseTargetSpec(s.target);
  requireTags(target, "asv node cameras --source");
  for (auto& f : finder_) f = std::make_unique<StreamFinder>(target, s.region);
  if (s.source2.empty()) {
    mono_ = openFrameSource(s.source);
  } else {
    pairs_.emplace(openFrameSource(s.source), openFrameSource(s.source2), s.max_skew_s);
  }
  if (s.wait_for_arm) {
    arm_up_ = false;
    subscribe<asv::joint_state_t>(ch_.joint_state, [this](const asv::joint_state_t&, std::int64_t) { arm_up_ = true; });
  }
}

const FrameSource& FootageCamerasNode::source(int n) const {
  if (pairs_) return pairs_->source(n);
  if (n != 1) throw InputError("footage cameras node: one source, no camera " + std::to_string(n));
  return *mono_;
}

bool FootageCamerasNode::readNext() {
  if (pairs_) {
    std::optional<StereoFrameSource::Pair> p = pairs_->next();
    if (!p) return false;
    pending_ = std::move(*p);
    return true;
  }
  std::optional<CapturedFrame> f = mono_->next();
  if (!f) return false;
  pending_.emplace();
  pending_->first = std::move(*f);
  return true;
}

std::int64_t FootageCamerasNode::tick(std::int64_t now) {
  if (finished_) return now + 1000000;
  if (!arm_up_) return now + 10000;
  if (!pending_ && !readNext()) {
    finished_ = true;
    return now;
  }
  // The frame's capture on this node's clock: the first frame now, each later one its source time after.
  if (!started_) {
    started_ = true;
    start_us_ = now;
    t0_s_ = pending_->first.t_s;
  }
  const std::int64_t due = start_us_ + static_cast<std::int64_t>(std::llround((pending_->first.t_s - t0_s_) * 1e6));
  if (now < due) return due;
  publishPending(due);
  pending_.reset();
  return now;  // the next frame read at the next tick
}

void FootageCamerasNode::publishPending(std::int64_t stamp) {
  const std::int64_t seq = pending_->first.index;
  const CameraFeatures f1 = featuresOf(1, pending_->first, seq, *finder_[0]);
  std::optional<CameraFeatures> f2;
  if (pairs_) f2 = featuresOf(2, pending_->second, seq, *finder_[1]);
  if (images_) {
    publish(ch_.image1, toMessage(stamp, seq, 1, pending_->first.image));
    if (f2) publish(ch_.image2, toMessage(stamp, seq, 2, pending_->second.image));
  }
  const std::int64_t latency = latencySince(stamp);
  publish(ch_.features1, toMessage(stamp, latency, f1));
  if (f2) publish(ch_.features2, toMessage(stamp, latency, *f2));
  ++published_;
}

FootageEstimatorNode::FootageEstimatorNode(lcm::LCM& lcm, Channels ch, const TargetSpec& target, const CameraModel& camera,
                                           const FootageTrackerOptions& options)
    : Node(lcm, std::move(ch)), target_(target), tracker_(target, camera, options) {
  requireTags(target, "asv node estimator --target");
  subscribeFeatures();
}

FootageEstimatorNode::FootageEstimatorNode(lcm::LCM& lcm, Channels ch, const TargetSpec& target, const StereoRig& rig,
                                           const FootageTrackerOptions& options)
    : Node(lcm, std::move(ch)), target_(target), tracker_(target, rig, options) {
  requireTags(target, "asv node estimator --target");
  subscribeFeatures();
}

void FootageEstimatorNode::subscribeFeatures() {
  subscribe<asv::image_features_t>(ch_.features1, [this](const asv::image_features_t& m, std::int64_t recv) { onFeatures(0, m, recv); }, 300);
  if (tracker_.stereo()) {
    subscribe<asv::image_features_t>(ch_.features2, [this](const asv::image_features_t& m, std::int64_t recv) { onFeatures(1, m, recv); }, 300);
  }
}

void FootageEstimatorNode::onFeatures(int slot, const asv::image_features_t& m, std::int64_t recv) {
  CameraFeatures f = fromMessage(m);
  if (f.camera != slot + 1) {
    throw InputError("image_features_t.camera: " + std::to_string(f.camera) + " on camera " + std::to_string(slot + 1) + "'s channel");
  }
  if (!seq_[slot].accept(f.frame)) {
    ++counters_.stale;
    return;
  }
  if (pending_[slot]) ++unpaired_;  // its partner never came
  pending_[slot] = Pending{std::move(f), m.utime, recv - m.latency_us};
  const int other = 1 - slot;
  if (pending_[other] && pending_[other]->f.frame < pending_[slot]->f.frame) {
    ++unpaired_;
    pending_[other].reset();
  }
  if (!tracker_.stereo() || (pending_[other] && pending_[other]->f.frame == pending_[slot]->f.frame)) estimate();
}

void FootageEstimatorNode::estimate() {
  const Pending& a = *pending_[0];
  if (!first_utime_) first_utime_ = a.utime;
  const double t_s = static_cast<double>(a.utime - *first_utime_) * 1e-6;
  const std::optional<TargetPoints> p1 = targetPoints(target_, a.f.detections);
  std::optional<TargetPoints> p2;
  if (pending_[1]) p2 = targetPoints(target_, pending_[1]->f.detections);
  const TrackedFrame t = tracker_.trackPoints(static_cast<int>(a.f.frame), t_s, p1, p2);
  PoseMessage p;
  p.utime = a.utime;
  p.seq = a.f.frame;
  p.parent = "c1";
  p.child = "o";
  if (t.detected) {
    p.estimate.c1Mo = t.cMo;
    p.estimate.cameras = t.stereo ? 2 : 1;
  }
  p.latency_us = latencySince(a.capture_us);
  publish(ch_.target_pose, toMessage(p));
  frames_.push_back(t);
  pending_[0].reset();
  pending_[1].reset();
}

std::unique_ptr<Node> makeFootageNode(const std::string& kind, lcm::LCM& lcm, const Channels& ch, const FootageNodeRequest& r, bool images) {
  if (r.sources.target.empty()) throw InputError("asv node " + kind + " on footage: --target is required (an apriltag or aprilgrid target)");
  if (kind == "cameras") {
    if (r.sources.source.empty()) throw InputError("asv node cameras --target: --source is required (the frames to read)");
    return std::make_unique<FootageCamerasNode>(lcm, ch, r.sources, images);
  }
  if (kind != "estimator") {
    throw InputError("asv node " + kind + ": only the cameras and estimator nodes read footage (--source, --target); the robot and the "
                     "controller run as in the simulation");
  }
  if (!r.sources.source.empty()) throw InputError("asv node estimator: --source is the cameras node's; the estimator takes --camera or --rig");
  if (r.camera.empty() == r.rig.empty()) throw InputError("asv node estimator --target: give --camera for one camera or --rig for two (not both)");
  const TargetSpec target = parseTargetSpec(r.sources.target);
  if (!r.camera.empty()) return std::make_unique<FootageEstimatorNode>(lcm, ch, target, readCamera(r.camera));
  return std::make_unique<FootageEstimatorNode>(lcm, ch, target, loadRig(r.rig).rig);
}

}  // namespace asv::msg
