// SPDX-License-Identifier: GPL-2.0-or-later
#include "robot/simulated_arm.h"

#include <algorithm>

#include "geometry/error.h"

namespace asv {

SimulatedArm::SimulatedArm(const ScrewChain& robot, const Eigen::VectorXd& q0) : robot_(robot), q_(q0) {
  robot.checkJoints(q0, "initial joints");
  if (!robot.positionLimitViolations(q0).empty()) throw InputError("initial joints: outside the robot's position limits");
  qdot_ = Eigen::VectorXd::Zero(q0.size());
  if (!robot.ideal()) plant_.emplace(robot, q0);
}

void SimulatedArm::stop() {
  if (plant_) {
    plant_->stop();
  } else {
    qdot_.setZero();
  }
}

void SimulatedArm::setShaping(bool on) {
  if (plant_) plant_->setShaping(on);
}

void SimulatedArm::command(const Eigen::VectorXd& qdot) {
  if (plant_) {
    plant_->command(qdot);
    return;
  }
  robot_.checkJoints(qdot, "joint velocity command");
  for (std::size_t i = 0; i < robot_.dof(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    const double vmax = robot_.joints()[i].limits.velocity_max;
    qdot_[k] = std::clamp(qdot[k], -vmax, vmax);
  }
}

void SimulatedArm::step(double dt) {
  if (plant_) {
    plant_->step(dt);
    return;
  }
  for (std::size_t i = 0; i < robot_.dof(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    const JointLimits& l = robot_.joints()[i].limits;
    const double next = q_[k] + qdot_[k] * dt;
    if (next > l.position_max || next < l.position_min) {
      q_[k] = std::clamp(next, l.position_min, l.position_max);
      qdot_[k] = 0.0;
    } else {
      q_[k] = next;
    }
  }
}

}  // namespace asv
