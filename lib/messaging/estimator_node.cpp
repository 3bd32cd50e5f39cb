// SPDX-License-Identifier: GPL-2.0-or-later
// EstimatorNode (node.h): the stereo pose of the target from both cameras' features.
#include "messaging/node.h"

#include <algorithm>
#include <cmath>

#include "geometry/error.h"
#include "messaging/node_detail.h"

namespace asv::msg {

using detail::latencySince;

EstimatorNode::EstimatorNode(lcm::LCM& lcm, Channels ch, const Scenario& sc)
    : Node(lcm, std::move(ch)), sc_(sc), estimator_(sc.makeEstimator()) {
  estimator_.warmUp(sc.cdMo);  // the first real frame without the cold-start cost
  if (sc_.active) {
    followCameraJoints(sc_, heads_, [this] { tryEstimate(); });
  }
  if (sc_.moving()) {
    // the servoed frame: camera 1, or the hand (active cameras; as Scenario::makeTrackingController)
    tracker_.emplace(sc_.robot, sc_.active ? Pose() : sc_.eMc1, sc_.servoGoal(), sc_.pbvs, sc_.tracking, sc_.converged_translation_mm,
                     sc_.converged_rotation_deg);
    // Keyed by reception (this node's clock), not by the robot's stamps (another host's clock).
    followJointState(sc_.robot, [this](const JointState& s, std::int64_t recv) { joints_.add(recv, s.q); });
  }
  subscribe<asv::image_features_t>(ch_.features1, [this](const asv::image_features_t& m, std::int64_t recv) { onFeatures(0, m, recv); }, 300);
  subscribe<asv::image_features_t>(ch_.features2, [this](const asv::image_features_t& m, std::int64_t recv) { onFeatures(1, m, recv); }, 300);
}

void EstimatorNode::onFeatures(int slot, const asv::image_features_t& m, std::int64_t recv) {
  CameraFeatures f = fromMessage(m);
  if (f.camera != slot + 1) {
    throw InputError("image_features_t.camera: " + std::to_string(f.camera) + " on camera " + std::to_string(slot + 1) + "'s channel");
  }
  if (!frames_[slot].accept(f.frame)) {
    ++counters_.stale;
    return;
  }
  if (pending_[slot]) ++unpaired_;  // its partner never came
  pending_[slot] = Pending{std::move(f), m.utime, recv - m.latency_us};
  const int other = 1 - slot;
  if (pending_[other] && pending_[other]->f.frame != pending_[slot]->f.frame && pending_[other]->utime <= pending_[slot]->utime) {
    ++unpaired_;
    pending_[other].reset();
  }
  tryEstimate();
}

void EstimatorNode::tryEstimate() {
  if (!pending_[0] || !pending_[1] || pending_[0]->f.frame != pending_[1]->f.frame) return;
  PoseMessage p;
  p.utime = std::min(pending_[0]->utime, pending_[1]->utime);
  p.seq = pending_[0]->f.frame;
  p.parent = "c1";
  p.child = "o";
  if (sc_.active) {
    // The frame's rig from its own camera-joint reading; not in yet: wait for it.
    const Eigen::VectorXd* reading = heads_.readings.find(p.seq);
    if (!reading) return;
    Pose eMc[2];
    for (int k = 0; k < 2; ++k) eMc[k] = heads_.believed[k]->eMc(sc_.active->believed(k + 1, heads_.layout.of(*reading, k + 1)));
    estimator_.setRig(eMc[0], eMc[1]);
    p.estimate = estimator_.estimate(&pending_[0]->f, mono_ ? nullptr : &pending_[1]->f);
    if (p.estimate.c1Mo) p.estimate.c1Mo = eMc[0] * *p.estimate.c1Mo;  // the hand is the servoed frame
    p.parent = "e";
  } else {
    p.estimate = estimator_.estimate(&pending_[0]->f, mono_ ? nullptr : &pending_[1]->f);
  }
  if (p.estimate.c1Mo && p.estimate.cameras == 2) ++stereo_poses_;
  const std::int64_t capture = std::min(pending_[0]->capture_us, pending_[1]->capture_us);
  p.latency_us = latencySince(capture);
  publish(ch_.target_pose, toMessage(p));
  ++poses_;
  if (tracker_) publishTargetState(p, capture);
  pending_[0].reset();
  pending_[1].reset();
}

void EstimatorNode::publishTargetState(const PoseMessage& p, std::int64_t capture_us) {
  // The capture and the joints, both on this node's clock.
  Eigen::VectorXd q;
  if (!joints_.at(capture_us, q)) {
    ++no_joints_;  // no joint state around the capture: the pose cannot be placed in {R}
    return;
  }
  tracker_->measurement(static_cast<double>(capture_us) * 1e-6, q, p.estimate);
  TargetStateMessage s;
  s.utime = capture_us;
  s.seq = p.seq;
  s.valid = tracker_->filter().initialized();
  s.seen = s.valid && p.estimate.c1Mo.has_value();
  s.cameras = s.seen ? p.estimate.cameras : 0;
  if (s.valid) {
    s.state = tracker_->filter().state();
    s.utime = static_cast<std::int64_t>(std::llround(s.state.t * 1e6));  // the newest measurement's instant
  }
  s.latency_us = latencySince(s.utime);
  publish(ch_.target_state, toMessage(s));
}

}  // namespace asv::msg
