// SPDX-License-Identifier: GPL-2.0-or-later
// LCM messages <-> libasv types. The from* functions validate what safeDecode() cannot: sizes that
// must match the robot, finite numbers, unit quaternions, enumerations; they throw asv::InputError
// naming the type, the field and the value.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <visp3/core/vpImage.h>

#include "messaging/types.h"
#include "servo/components.h"
#include "servo/target_filter.h"

namespace asv::msg {

struct JointState {
  std::int64_t utime = 0, seq = 0;
  Eigen::VectorXd q, qdot;
  bool stopped = false;
};
struct JointCommand {
  std::int64_t utime = 0, seq = 0, pose_utime = 0;
  Eigen::VectorXd qdot;
};
struct ServoStatus {
  std::int64_t utime = 0, seq = 0;
  std::int64_t pose_utime = 0;  ///< the pose the controller acted on (its own host's clock: it echoes the pose's utime)
  ServoController::Output out;
  int iterations = 0;
  int stale_poses = 0;    ///< poses refused as stale so far
  int decode_errors = 0;  ///< messages refused as malformed or invalid so far
};
struct PoseMessage {
  std::int64_t utime = 0, seq = 0;
  std::string parent, child;
  TargetEstimate estimate;
};

/// The estimator's target state (target_state_t): the filter's state, whether the newest frame
/// measured the target and with how many cameras.
struct TargetStateMessage {
  std::int64_t utime = 0, seq = 0;
  bool valid = false, seen = false;
  int cameras = 0;
  TargetFilter::State state;  ///< state.t is utime in seconds
};

asv::joint_state_t toMessage(const JointState& s);
JointState fromMessage(const asv::joint_state_t& m, std::size_t dof);

asv::joint_command_t toMessage(const JointCommand& c);
JointCommand fromMessage(const asv::joint_command_t& m, std::size_t dof);

asv::image_features_t toMessage(std::int64_t utime, const CameraFeatures& f);
CameraFeatures fromMessage(const asv::image_features_t& m);

asv::pose_t toMessage(const PoseMessage& p);
/// Requires valid in {0, 1}, num_cameras in {0, 1, 2} (>= 1 when valid), a unit quaternion (1e-6).
PoseMessage fromMessage(const asv::pose_t& m);

asv::servo_status_t toMessage(const ServoStatus& s);
/// Checks state and flags; the message itself is what callers use.
void validate(const asv::servo_status_t& m);

asv::target_state_t toMessage(const TargetStateMessage& s);
/// Requires valid, seen in {0, 1} (seen only when valid), num_cameras in {0, 1, 2} (>= 1 when seen),
/// finite numbers, a unit quaternion (1e-6), covariances symmetric (1e-9 relative) with positive diagonals.
TargetStateMessage fromMessage(const asv::target_state_t& m);

asv::image_t toMessage(std::int64_t utime, std::int64_t seq, int camera, const vpImage<unsigned char>& image);
vpImage<unsigned char> fromMessage(const asv::image_t& m);

}  // namespace asv::msg
