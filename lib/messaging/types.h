// SPDX-License-Identifier: GPL-2.0-or-later
// The generated LCM types (lcm_types/*.lcm, package asv) and their documented maximums.
#pragma once

#include <cstdint>

#include <asv/image_features_t.hpp>
#include <asv/image_t.hpp>
#include <asv/joint_command_t.hpp>
#include <asv/joint_state_t.hpp>
#include <asv/pose_t.hpp>
#include <asv/servo_status_t.hpp>
#include <asv/tag_detection_t.hpp>
#include <asv/target_state_t.hpp>

namespace asv::msg {
constexpr std::int64_t kMaxJoints = 16;             ///< joint_state_t / joint_command_t num_joints
constexpr std::int64_t kMaxDetections = 64;         ///< image_features_t num_detections
constexpr std::int64_t kMaxImageSide = 4096;        ///< image_t width, height
constexpr std::int64_t kMaxImageBytes = 16 << 20;   ///< image_t size
constexpr int kMaxFrameName = 64;                   ///< pose_t frame names
}  // namespace asv::msg
