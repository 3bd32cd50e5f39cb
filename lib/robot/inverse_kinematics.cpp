// SPDX-License-Identifier: GPL-2.0-or-later
#include "robot/inverse_kinematics.h"

#include <Eigen/Dense>

namespace asv {
namespace {

// The twist (v, theta u) in the tool frame that takes the current tool pose to the goal.
Eigen::Matrix<double, 6, 1> toolError(const Pose& rMe, const Pose& rMe_goal) {
  const Pose eMg = rMe.inverse() * rMe_goal;
  Eigen::Matrix<double, 6, 1> e;
  e << eMg.t, eMg.q.toRotationVector();
  return e;
}
}  // namespace

bool inverseKinematics(const ScrewChain& robot, const Pose& rMe, const Eigen::VectorXd& q_start, Eigen::VectorXd& q) {
  q = q_start;
  for (int it = 0; it < 200; ++it) {
    const Eigen::Matrix<double, 6, 1> e = toolError(robot.forwardKinematics(q), rMe);
    if (e.head<3>().norm() < 1e-9 && e.tail<3>().norm() < 1e-9) return robot.positionLimitViolations(q).empty();
    const Eigen::MatrixXd J = robot.jacobianTool(q);
    const double lambda = 1e-4;
    Eigen::VectorXd dq = J.transpose() * (J * J.transpose() + lambda * Eigen::MatrixXd::Identity(6, 6)).ldlt().solve(e);
    const double n = dq.norm();
    if (n > 0.3) dq *= 0.3 / n;  // small steps keep it on one branch
    q += dq;
  }
  return false;
}

}  // namespace asv
