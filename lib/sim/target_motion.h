// SPDX-License-Identifier: GPL-2.0-or-later
// How the simulated target moves in the robot base {R}: static, at a constant twist (linear), or on
// a circle in {R}'s x-y plane. The scenario's `target_motion:` block (docs/tracking.md).
#pragma once

#include <Eigen/Core>

#include "geometry/pose.h"
#include "io/yaml_fields.h"

namespace asv {

struct TargetMotion {
  enum class Type { Static, Linear, Circle };
  Type type = Type::Static;
  double start_s = 0.0;                                        ///< simulated time at which it starts moving
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();      ///< linear: the tag centre's velocity, axes of {R}
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();  ///< linear: rotation about the tag centre, axes of {R}
  double radius_m = 0.0, period_s = 0.0;                       ///< circle

  bool moves() const;
  /// rMo at simulated time t for a target that was at rMo0 until start_s.
  Pose at(const Pose& rMo0, double t) const;
  /// The tag's twist at t in {R}: the velocity of its centre and its angular velocity.
  struct Twist {
    Eigen::Vector3d v = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  };
  Twist twist(const Pose& rMo0, double t) const;
  /// The largest speed of the tag centre (m/s) over the motion.
  double speed() const;
};

/// Reads a `target_motion:` mapping; throws asv::InputError naming the field for an unknown key or
/// type, a non-finite value, a negative start, or a non-positive radius or period.
TargetMotion readTargetMotion(const io::Field& f);
const char* toString(TargetMotion::Type t);

}  // namespace asv
