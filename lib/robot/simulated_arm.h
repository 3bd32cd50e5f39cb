// SPDX-License-Identifier: GPL-2.0-or-later
// A simulated serial arm: joint velocity commands in, integrated joint positions out. A robot with
// no dynamics in its file (ScrewChain::ideal) is the ideal arm: the command, clamped to the
// velocity limits, is the joints' velocity at once. Any other is ArmPlant at 1 kHz: latency,
// acceleration and jerk limits judged and counted, the velocity loop, the encoders' resolution.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "robot/arm_plant.h"
#include "robot/screw_chain.h"

namespace asv {

class SimulatedArm {
 public:
  /// Throws asv::InputError if q0 has the wrong size, is not finite or violates a position limit.
  SimulatedArm(const ScrewChain& robot, const Eigen::VectorXd& q0);
  /// The velocity commanded from now on (the ideal arm clamps it to the velocity limits). Throws
  /// asv::InputError for a wrong size or a non-finite value (the arm keeps its previous command).
  void command(const Eigen::VectorXd& qdot);
  void stop();
  /// Integrates dt seconds; a joint reaching a position limit stops there.
  void step(double dt);
  /// Command shaping (JerkLimitedRamp) between the command and the arm; no effect on the ideal arm.
  void setShaping(bool on);
  const Eigen::VectorXd& q() const { return plant_ ? plant_->q() : q_; }           ///< TRUE joint positions
  const Eigen::VectorXd& qdot() const { return plant_ ? plant_->qdot() : qdot_; }  ///< TRUE joint velocities
  /// The joints as the encoders read them (q at their resolution).
  Eigen::VectorXd encoders() const { return plant_ ? plant_->encoders() : q_; }
  Pose rMe() const { return robot_.forwardKinematics(q()); }
  const ScrewChain& robot() const { return robot_; }
  /// The plant's violations and peaks (none for the ideal arm).
  const PlantRecord& record() const { return plant_ ? plant_->record() : ideal_record_; }
  bool aborted() const { return record().aborted; }
  /// What the arm adds to a command's delay (0 for the ideal arm): ArmPlant::effectiveDelay.
  double effectiveDelay() const { return plant_ ? plant_->effectiveDelay() : 0.0; }
  /// ArmPlant::takePeaks; empty vectors for the ideal arm.
  void takePeaks(Eigen::VectorXd& acceleration_ratio, Eigen::VectorXd& jerk_ratio) {
    if (plant_) {
      plant_->takePeaks(acceleration_ratio, jerk_ratio);
    } else {
      acceleration_ratio.resize(0);
      jerk_ratio.resize(0);
    }
  }

 private:
  const ScrewChain& robot_;
  Eigen::VectorXd q_, qdot_;
  std::optional<ArmPlant> plant_;
  PlantRecord ideal_record_;
};

}  // namespace asv
