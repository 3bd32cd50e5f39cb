// SPDX-License-Identifier: GPL-2.0-or-later
// How the simulated target moves in the robot base {R}: static; at a constant twist (linear); on a
// circle in {R}'s x-y plane; along sines per axis (a figure-8 in one line); through piecewise
// segments of constant acceleration or turn rate; stop-and-go along a line; or a seeded,
// band-limited random path within a speed and an acceleration. Each moving type may also turn
// about the tag's centre at a constant angular velocity. The scenario's `target_motion:` block
// (docs/tracking.md).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "geometry/pose.h"
#include "io/yaml_fields.h"

namespace asv {

struct TargetMotion {
  enum class Type { Static, Linear, Circle, Sine, Piecewise, StopAndGo, Random };
  Type type = Type::Static;
  double start_s = 0.0;                                        ///< simulated time at which it starts moving
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();      ///< linear: the centre's velocity; piecewise: its initial one (axes of {R})
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();  ///< rotation about the tag centre, axes of {R}
  double radius_m = 0.0, period_s = 0.0;                       ///< circle

  /// One sinusoid of the centre along an axis of {R}: A (sin(w tau + phi) - sin(phi)), tau from the
  /// start (sine: one per axis; random: several per axis).
  struct Harmonic {
    int axis = 0;
    double amplitude_m = 0, omega_rad_s = 0, phase_rad = 0;
  };
  std::vector<Harmonic> harmonics;
  /// piecewise: each segment a constant acceleration (axes of {R}) or a turn of the velocity in
  /// {R}'s x-y plane at a constant rate; after the last, the centre keeps its velocity.
  struct Segment {
    double duration_s = 0;
    bool turn = false;
    Eigen::Vector3d acceleration_m_s2 = Eigen::Vector3d::Zero();
    double turn_rate_rad_s = 0;
  };
  std::vector<Segment> segments;
  /// stop_and_go: along `direction` (unit), from rest to speed_m_s at acceleration_m_s2 and back
  /// to rest within move_s, then still for stop_s, over and over.
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
  double speed_m_s = 0, acceleration_m_s2 = 0, move_s = 0, stop_s = 0;

  bool moves() const;
  /// rMo at simulated time t for a target that was at rMo0 until start_s.
  Pose at(const Pose& rMo0, double t) const;
  /// The tag's twist at t in {R}: the velocity of its centre and its angular velocity.
  struct Twist {
    Eigen::Vector3d v = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  };
  Twist twist(const Pose& rMo0, double t) const;
  /// The largest speed of the tag centre (m/s) over the motion (over its first 100 s for the types
  /// that are not constant).
  double speed() const;
  /// The centre's offset from its start and its velocity, tau seconds after start_s.
  void centre(double tau, Eigen::Vector3d& offset, Eigen::Vector3d& velocity) const;
};

/// Reads a `target_motion:` mapping, key by key for its type; throws asv::InputError naming the
/// field for an unknown key or type, a key of another type, a non-finite value, a negative start,
/// or a value outside its range.
TargetMotion readTargetMotion(const io::Field& f);
const char* toString(TargetMotion::Type t);

/// The random type's harmonics: `per_axis` sinusoids on each axis with a nonzero weight, their
/// frequencies drawn (seeded) between a tenth of bandwidth_hz and bandwidth_hz, each starting at
/// rest, scaled so that the centre's speed stays within max_speed_m_s and its acceleration within
/// max_acceleration_m_s2.
std::vector<TargetMotion::Harmonic> randomHarmonics(std::uint64_t seed, const Eigen::Vector3d& axes, double max_speed_m_s,
                                                    double max_acceleration_m_s2, double bandwidth_hz, int per_axis = 6);

}  // namespace asv
