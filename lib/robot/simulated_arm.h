// SPDX-License-Identifier: GPL-2.0-or-later
// A simulated serial arm: joint velocity commands in, integrated joint positions out, with the
// robot's velocity and position limits enforced.
#pragma once

#include <Eigen/Core>

#include "robot/screw_chain.h"

namespace asv {

/// The integrated 6R arm: joint velocities in, joint positions out.
class SimulatedArm {
 public:
  /// Throws asv::InputError if q0 has the wrong size, is not finite or violates a position limit.
  SimulatedArm(const ScrewChain& robot, const Eigen::VectorXd& q0);
  /// The velocity applied from now on, clamped to the velocity limits (each joint). Throws
  /// asv::InputError for a wrong size or a non-finite value (the arm keeps its previous command).
  void command(const Eigen::VectorXd& qdot);
  void stop() { qdot_.setZero(); }
  /// Integrates dt seconds; a joint reaching a position limit stops there.
  void step(double dt);
  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& qdot() const { return qdot_; }
  Pose rMe() const { return robot_.forwardKinematics(q_); }
  const ScrewChain& robot() const { return robot_; }

 private:
  const ScrewChain& robot_;
  Eigen::VectorXd q_, qdot_;
};

}  // namespace asv
