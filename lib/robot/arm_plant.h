// SPDX-License-Identifier: GPL-2.0-or-later
// A real arm's joint-velocity interface as a plant integrated at 1 kHz: the command reaches the
// joints after the arm's latency, is judged against the velocity, acceleration and jerk limits
// (each breach counted, by joint, kind and time), clamped or answered by a stop (a Franka-style
// reflex), and followed by each joint's velocity loop; the encoders read the joints at their
// resolution. JerkLimitedRamp is the online smoothing that keeps a command inside the limits.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <string>
#include <utility>
#include <vector>

#include "robot/screw_chain.h"

namespace asv {

/// Online jerk-limited smoothing of one joint's velocity: each tick moves towards the target
/// velocity as fast as the acceleration and jerk limits allow, braking ahead so that it arrives
/// without overshoot. Its output never breaks |v| <= v_max, |a| <= a_max, |j| <= j_max (limits of
/// 0: none), judged, as the plant judges, on differences of the velocity at the tick.
class JerkLimitedRamp {
 public:
  /// The next velocity after h seconds towards `target` (clamped to +-v_max).
  double step(double target, double h, const JointLimits& limits);
  double velocity() const { return v_; }
  double acceleration() const { return a_; }
  /// Continues from velocity v and acceleration a (what the joint was last seen doing).
  void set(double v, double a) {
    v_ = v;
    a_ = a;
  }

 private:
  double v_ = 0.0, a_ = 0.0;
};

/// One breach of a joint limit by the velocity the arm was commanded (counted once, when it
/// starts: a command over its limit for 30 ticks is one violation).
struct LimitViolation {
  enum class Kind { Velocity, Acceleration, Jerk, Position };
  Kind kind = Kind::Velocity;
  int joint = 0;      ///< 0-based
  double time_s = 0;  ///< the arm's time
  double value = 0, limit = 0;  ///< rad/s, rad/s^2, rad/s^3 or rad (the limit passed)
};
const char* toString(LimitViolation::Kind kind);

/// What the plant saw: the violations (the first kMaxRecorded in detail), the peaks of the
/// commanded acceleration and jerk over their limits, and whether (and why) it stopped.
struct PlantRecord {
  static constexpr std::size_t kMaxRecorded = 1000;
  int counts[4] = {0, 0, 0, 0};  ///< by LimitViolation::Kind
  std::vector<LimitViolation> violations;
  double max_velocity_ratio = 0, max_acceleration_ratio = 0, max_jerk_ratio = 0;
  bool aborted = false;
  std::string abort_reason;
  int total() const { return counts[0] + counts[1] + counts[2] + counts[3]; }
  int count(LimitViolation::Kind k) const { return counts[static_cast<int>(k)]; }
};

/// The arm as a plant (ScrewChain::plant() and the joints' acceleration and jerk limits).
class ArmPlant {
 public:
  static constexpr double kTick = 1e-3;  ///< 1 kHz

  /// Throws asv::InputError for q0 of the wrong size, not finite or outside the position limits.
  ArmPlant(const ScrewChain& robot, const Eigen::VectorXd& q0);
  /// The velocity command from now on (it reaches the joints command_latency_s later). Throws
  /// asv::InputError for a wrong size or a non-finite value.
  void command(const Eigen::VectorXd& qdot);
  /// Stops the arm now: the command is zero (shaped when shaping is on).
  void stop();
  /// With shaping, the command passes JerkLimitedRamp before the arm sees it (the controller's side
  /// of the interface): it then never breaks a velocity, acceleration or jerk limit.
  void setShaping(bool on) { shaping_ = on; }
  bool shaping() const { return shaping_; }
  /// Integrates dt seconds in ticks of at most 1 ms.
  void step(double dt);

  const Eigen::VectorXd& q() const { return q_; }        ///< the TRUE joint positions
  const Eigen::VectorXd& qdot() const { return qdot_; }  ///< the TRUE joint velocities
  Eigen::VectorXd encoders() const;                      ///< q at the encoders' resolution
  double time() const { return t_; }
  const PlantRecord& record() const { return record_; }
  /// The delay the shaper-free plant adds to a velocity command: the latency and the velocity
  /// loop's lag (its time constant, or 2 zeta / omega of a second-order loop), the slowest joint's.
  double effectiveDelay() const;
  /// Each joint's peak |commanded acceleration| / limit and |jerk| / limit since the last call (0
  /// for a joint without that limit), then restarts them.
  void takePeaks(Eigen::VectorXd& acceleration_ratio, Eigen::VectorXd& jerk_ratio);

 private:
  void tick(double h);
  double judge(std::size_t i, double v_ref, double h);
  void violate(LimitViolation::Kind kind, std::size_t joint, double value, double limit);
  void abort(const LimitViolation& v);

  const ScrewChain& robot_;
  Eigen::VectorXd q_, qdot_, qddot_;               // the joints (qddot_: second-order loops' state)
  Eigen::VectorXd command_;                        // the latest command (before the shaper)
  std::deque<std::pair<double, Eigen::VectorXd>> in_flight_;  // (time it reaches the arm, command)
  Eigen::VectorXd reference_;                      // what the arm is commanded now (after the latency)
  Eigen::VectorXd last_ref_, last_ref_acc_;        // the previous tick's reference and its acceleration
  Eigen::VectorXd applied_, applied_acc_;
  Eigen::VectorXd peak_acc_, peak_jerk_;           // takePeaks()'s          // what the joints were last commanded, after the arm's own limiter
  std::vector<JerkLimitedRamp> shapers_, clamps_;  // the controller's shaping; the arm's own clamp
  std::vector<bool> over_[4];                      // per kind and joint: over its limit at the last tick
  PlantRecord record_;
  double t_ = 0.0;
  bool shaping_ = false;
  bool stopped_ = false;
};

}  // namespace asv
