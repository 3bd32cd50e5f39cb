// SPDX-License-Identifier: GPL-2.0-or-later
#include "messaging/mirror.h"

#include "messaging/codec.h"

namespace asv::msg {

namespace {
JointState stateOf(std::int64_t utime, std::int64_t seq, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) {
  JointState s;
  s.utime = utime;
  s.seq = seq;
  s.q = q;
  s.qdot = qdot;
  return s;
}
}  // namespace

void LcmMirror::jointState(std::int64_t utime, std::int64_t seq, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) {
  send(ch_.joint_state, toMessage(stateOf(utime, seq, q, qdot)));
}
void LcmMirror::features(std::int64_t utime, const CameraFeatures& f) {
  send(f.camera == 1 ? ch_.features1 : ch_.features2, toMessage(utime, 0, f));  // simulated time: published at capture
}
void LcmMirror::frame(std::int64_t utime, const StereoCameraSim::Frame& f) {
  if (!images_) return;
  send(ch_.image1, toMessage(utime, f.features1.frame, 1, f.image1));
  send(ch_.image2, toMessage(utime, f.features2.frame, 2, f.image2));
}
void LcmMirror::cameraJoints(std::int64_t utime, std::int64_t seq, const Eigen::VectorXd& reading, const Eigen::VectorXd& rates) {
  send(ch_.camera_joint_state, toMessage(stateOf(utime, seq, reading, rates)));
}
void LcmMirror::targetPose(std::int64_t utime, std::int64_t seq, const TargetEstimate& e, const char* parent) {
  PoseMessage p;
  p.utime = utime;
  p.seq = seq;
  p.parent = parent;
  p.child = "o";
  p.estimate = e;
  send(ch_.target_pose, toMessage(p));
}
void LcmMirror::command(std::int64_t utime, std::int64_t seq, std::int64_t pose_utime, const Eigen::VectorXd& qdot) {
  JointCommand c;
  c.utime = utime;
  c.seq = seq;
  c.pose_utime = pose_utime;
  c.qdot = qdot;
  send(ch_.joint_command, toMessage(c));
}
void LcmMirror::status(std::int64_t utime, std::int64_t seq, const ServoController::Output& out, int iterations) {
  ServoStatus status;  // in-process: the pose acted on is this step's, and nothing is lost or refused
  status.utime = utime;
  status.seq = seq;
  status.pose_utime = utime;
  status.pose_age_us = 0;
  status.out = out;
  status.iterations = iterations;
  send(ch_.servo_status, toMessage(status));
}

}  // namespace asv::msg
