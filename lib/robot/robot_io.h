// SPDX-License-Identifier: GPL-2.0-or-later
// Robot description files (config/robots/*.yaml): screw axes, points, limits (deg at the edge), tool M.
#pragma once

#include <string>

#include "robot/screw_chain.h"

namespace asv {

/// Loads a ScrewChain; throws asv::InputError naming the file and field on any problem.
ScrewChain loadRobot(const std::string& file);

}  // namespace asv
