// SPDX-License-Identifier: GPL-2.0-or-later
// Inverse kinematics of a screw-axis arm, numerically from a starting configuration.
#pragma once

#include <Eigen/Core>

#include "robot/screw_chain.h"

namespace asv {

/// Numeric inverse kinematics (damped least squares on the tool Jacobian) from q_start; false if it
/// does not reach rMe within 1e-9 m / 1e-9 rad or leaves the joint limits.
bool inverseKinematics(const ScrewChain& robot, const Pose& rMe, const Eigen::VectorXd& q_start, Eigen::VectorXd& q);

}  // namespace asv
