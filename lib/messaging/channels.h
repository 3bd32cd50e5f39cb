// SPDX-License-Identifier: GPL-2.0-or-later
// The LCM channel names, in one place. Every node and tool takes `--channel KEY=NAME` to override one.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace asv::msg {

struct Channels {
  std::string joint_state = "ASV_JOINT_STATE";      ///< joint_state_t, robot -> cameras, controller
  std::string joint_command = "ASV_JOINT_COMMAND";  ///< joint_command_t, controller -> robot
  std::string features1 = "ASV_FEATURES_C1";        ///< image_features_t, cameras -> estimator
  std::string features2 = "ASV_FEATURES_C2";
  std::string image1 = "ASV_IMAGE_C1";              ///< image_t (only with --images)
  std::string image2 = "ASV_IMAGE_C2";
  std::string target_pose = "ASV_TARGET_POSE";      ///< pose_t c1Mo, estimator -> controller
  std::string servo_status = "ASV_SERVO_STATUS";    ///< servo_status_t, controller -> anyone
  std::string target_state = "ASV_TARGET_STATE";    ///< target_state_t in {R}, estimator -> controller (tracking)
  std::string truth = "ASV_TRUTH";                  ///< pose_t c1 -> o_true: the simulation's TRUE c1Mo, cameras -> anyone
  /// Active cameras (docs/active.md): both cameras' joints in one message, camera 1's first.
  std::string camera_joint_state = "ASV_CAMERA_JOINT_STATE";      ///< joint_state_t, encoder readings at each frame's capture, cameras -> estimator, controller
  std::string camera_joint_command = "ASV_CAMERA_JOINT_COMMAND";  ///< joint_command_t, gaze rates, controller -> cameras

  /// Applies "KEY=NAME" (KEY one of the member names above); throws asv::InputError naming the
  /// key or the value when it is unknown or not a valid channel name.
  void set(const std::string& key_equals_name);
  /// The default channels with each "KEY=NAME" of `overrides` applied, as set() does.
  static Channels withOverrides(const std::vector<std::string>& overrides);
  std::vector<std::pair<std::string, std::string>> list() const;
};

}  // namespace asv::msg
