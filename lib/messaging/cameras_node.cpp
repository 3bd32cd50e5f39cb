// SPDX-License-Identifier: GPL-2.0-or-later
// CamerasNode (node.h): both cameras rendered and detected at the frame rate, their features (and
// images), and the active cameras' joints.
#include "messaging/node.h"

#include <algorithm>
#include <cmath>

#include "geometry/error.h"
#include "messaging/node_detail.h"

namespace asv::msg {

using detail::latencySince;
using detail::checkCameraJointCount;

namespace {
constexpr std::int64_t kHeadWatchdogUs = 100000;  // the camera heads stop 100 ms after the last command
}  // namespace

CamerasNode::CamerasNode(lcm::LCM& lcm, Channels ch, const Scenario& scenario, bool images)
    : Node(lcm, std::move(ch)), sc_(scenario), cameras_(sc_.scene()), images_(images) {
  period_us_ = static_cast<std::int64_t>(std::llround(sc_.dt_s * 1e6));
  cameras_.warmUp(sc_.robot.forwardKinematics(sc_.q0));
  cameras_.setWholeFrames(images_);  // published images are whole; else only what is detected is drawn
  followJointState(sc_.robot, q_);
  if (!sc_.active) return;
  const ActiveCameras& a = *sc_.active;
  heads_layout_ = a.layout();
  encoder_rng_.seed(a.seed);
  for (int k = 0; k < 2; ++k) {
    if (a.truth(k + 1).chain()) heads_[k].emplace(*a.truth(k + 1).chain(), a.theta0[k]);
  }
  subscribe<asv::joint_command_t>(ch_.camera_joint_command, [this](const asv::joint_command_t& m, std::int64_t recv) {
    checkCameraJointCount(m.num_joints, heads_layout_, "joint_command_t");
    const JointCommand c = fromMessage(m, heads_layout_.dof());
    if (!head_commands_.accept(c.seq)) {
      ++counters_.stale;
      return;
    }
    stepHeads(recv);  // the old rates up to now
    for (int k = 0; k < 2; ++k) {
      if (heads_[k]) heads_[k]->command(heads_layout_.of(c.qdot, k + 1));
    }
    last_head_command_recv_ = recv;
    heads_stopped_ = false;
  }, 300);
}

void CamerasNode::stepHeads(std::int64_t now) {
  if (last_head_step_ == 0) last_head_step_ = now;
  const auto step = [&](std::int64_t to) {
    if (to <= last_head_step_) return;
    for (auto& h : heads_) {
      if (h) h->step(static_cast<double>(to - last_head_step_) * 1e-6);
    }
    last_head_step_ = to;
  };
  const std::int64_t expiry = last_head_command_recv_ + kHeadWatchdogUs;
  if (!heads_stopped_ && now > expiry) {
    step(expiry);
    for (auto& h : heads_) {
      if (h) h->stop();
    }
    heads_stopped_ = true;
  }
  step(now);
}

std::int64_t CamerasNode::tick(std::int64_t now) {
  if (sc_.active) stepHeads(now);
  if (next_frame_ == 0) next_frame_ = now;
  if (now < next_frame_) return next_frame_;
  if (!q_) {
    next_frame_ = now + period_us_;
    return next_frame_;
  }
  const std::int64_t seq = seq_++;
  const bool occluded = seq >= sc_.occlusion_start && seq < sc_.occlusion_end;
  // The world (the joints, the moving target on this node's clock, which starts at its first frame)
  // is sampled now.
  if (world_start_ == INT64_MIN) world_start_ = now;
  const double t = static_cast<double>(now - world_start_) * 1e-6;
  const Pose rMe = sc_.robot.forwardKinematics(*q_);
  StereoCameraSim::Exposure x{rMe, rMe, sc_.rMoAt(t), sc_.rMoAt(t + sc_.timing.exposure_s)};
  x.t_open_s = t;
  // Active cameras: the heads' TRUE joints now (they move little in an exposure), and their
  // encoders read at the capture.
  Eigen::VectorXd reading[2];
  if (sc_.active) {
    const ActiveCameras& a = *sc_.active;
    Eigen::VectorXd theta[2];
    for (int k = 0; k < 2; ++k) {
      if (heads_[k]) {
        theta[k] = heads_[k]->q();
        reading[k] = a.encoders[k].read(theta[k], encoder_rng_);
      }
    }
    x.eMc1_true = a.true1.eMc(theta[0]);
    x.eMc2_true = a.true2.eMc(theta[1]);
  }
  const StereoCameraSim::Frame f = cameras_.capture(x, seq, occluded, sc_.motion_blur);
  // The frame's stamp. A moving target: the instant the world was sampled, which the estimator pairs
  // with the joints of that instant to place the pose in {R}. A still one: when the image exists
  // (sampled, then rendered: the simulated exposure and read-out), so that the controller's
  // staleness limit (two camera periods) counts from the image, however slow the renderer is.
  const std::int64_t captured = sc_.moving() ? now : now + static_cast<std::int64_t>(f.render_s * 1e6);
  if (images_) {
    publish(ch_.image1, toMessage(captured, seq, 1, f.image1));
    publish(ch_.image2, toMessage(captured, seq, 2, f.image2));
  }
  // The stamp's age at publication, on this node's clock: what a receiver on another host adds to
  // its own (now - reception) instead of comparing this stamp with its clock.
  const std::int64_t latency = latencySince(captured);
  if (sc_.active) {
    // Before the features: the estimator has the frame's rig when its features come.
    JointState s;
    s.utime = captured;
    s.seq = seq;
    s.q = heads_layout_.join(reading[0], reading[1]);
    s.qdot = heads_layout_.join(heads_[0] ? heads_[0]->qdot() : Eigen::VectorXd(), heads_[1] ? heads_[1]->qdot() : Eigen::VectorXd());
    s.stopped = heads_stopped_;
    publish(ch_.camera_joint_state, toMessage(s));
  }
  publish(ch_.features1, toMessage(captured, latency, f.features1));
  publish(ch_.features2, toMessage(captured, latency, f.features2));
  // The TRUE pose of the servoed frame: camera 1 (fixed rig) or the hand (active cameras).
  PoseMessage truth;
  truth.utime = captured;
  truth.seq = seq;
  truth.parent = sc_.active ? "e" : "c1";
  truth.child = "o_true";
  truth.estimate.c1Mo = sc_.active ? *x.eMc1_true * f.c1Mo_true : f.c1Mo_true;
  truth.estimate.cameras = 2;
  publish(ch_.truth, toMessage(truth));
  cameras_.reacquire(f);  // after the features are out: not on the loop's critical path
  next_frame_ += period_us_;
  const std::int64_t done = wallMicros();
  if (next_frame_ <= done) {  // could not keep the camera rate: skip, do not bunch frames
    ++late_;
    next_frame_ = done + period_us_;
  }
  return next_frame_;
}

}  // namespace asv::msg
