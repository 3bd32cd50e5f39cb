// SPDX-License-Identifier: GPL-2.0-or-later
// Helpers the nodes' files share (node.cpp and the *_node.cpp files), not part of the API.
#pragma once

#include <cstdint>

#include "servo/active_cameras.h"

namespace asv::msg::detail {

/// A stamp's age now on this node's clock, as the latency_us fields carry it (0..kMaxLatencyUs).
std::int64_t latencySince(std::int64_t stamp_us);

/// Throws asv::InputError naming `type`.num_joints unless n is the cameras' joint count.
void checkCameraJointCount(std::int32_t n, const CameraJointLayout& layout, const char* type);

}  // namespace asv::msg::detail
