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
  std::int64_t pose_utime = 0;  ///< the pose the controller acted on (echoes the pose's utime: the publisher's clock)
  std::int64_t pose_age_us = -1;  ///< that capture's age at this command (latency_us + time here); -1: no pose
  ServoController::Output out;
  int iterations = 0;
  int stale_poses = 0;    ///< poses refused as stale so far
  int decode_errors = 0;  ///< messages refused as malformed or invalid so far
  int lost_poses = 0;         ///< frames whose pose (or target state) never arrived: gaps in their seq
  int lost_joint_states = 0;  ///< joint states that never arrived: gaps in their seq
};
/// The most a message may say its capture is old at publication (latency_us fields), µs.
constexpr std::int64_t kMaxLatencyUs = 10000000;

struct PoseMessage {
  std::int64_t utime = 0, seq = 0;
  /// The capture's age when the pose was published, summed over the hops, each measured on its own
  /// host's clock (0..kMaxLatencyUs): a receiver's age of the pose is this plus its own
  /// (now - reception), with no other host's clock involved.
  std::int64_t latency_us = 0;
  std::string parent, child;
  TargetEstimate estimate;
};

/// The estimator's target state (target_state_t): the filter's state, whether the newest frame
/// measured the target and with how many cameras.
struct TargetStateMessage {
  std::int64_t utime = 0, seq = 0;
  std::int64_t latency_us = 0;  ///< utime's age at publication, as PoseMessage::latency_us
  bool valid = false, seen = false;
  int cameras = 0;
  TargetFilter::State state;  ///< state.t is utime in seconds
};

asv::joint_state_t toMessage(const JointState& s);
JointState fromMessage(const asv::joint_state_t& m, std::size_t dof);

asv::joint_command_t toMessage(const JointCommand& c);
JointCommand fromMessage(const asv::joint_command_t& m, std::size_t dof);

/// latency_us: from utime to the publication, on the publisher's clock (0..kMaxLatencyUs).
asv::image_features_t toMessage(std::int64_t utime, std::int64_t latency_us, const CameraFeatures& f);
/// Also requires latency_us in 0..kMaxLatencyUs (read from the message by who needs it).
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
