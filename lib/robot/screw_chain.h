// SPDX-License-Identifier: GPL-2.0-or-later
// Serial arm described by screw axes (docs/math.md §1, eq 2): joint i rotates about the line through
// s_o,i along S_i (both in {R} at the zero pose); the tool pose is A_RT(q) = D_1 ... D_n M.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/pose.h"

namespace asv {

/// Position (rad), velocity (rad/s), acceleration (rad/s^2) and jerk (rad/s^3) limits of one
/// revolute joint; an acceleration or jerk limit of 0 is none.
struct JointLimits {
  double position_min = -M_PI;
  double position_max = M_PI;
  double velocity_max = 1.0;
  double acceleration_max = 0.0;
  double jerk_max = 0.0;
};

/// A joint's velocity loop (the drive following its velocity command): first order with
/// time_constant_s, second order with bandwidth_hz and damping, or none (the command is the
/// velocity) when both are 0.
struct VelocityLoop {
  double time_constant_s = 0.0;
  double bandwidth_hz = 0.0;
  double damping = 0.7;
};

/// What the arm does with a command that breaks a limit: clamp it (and count it), or stop (a
/// Franka-style reflex: the arm stops and reports why).
enum class LimitPolicy { Clamp, Abort };

/// The arm's interface as a whole: its command latency, its encoders' resolution, its policy.
struct ArmPlantSettings {
  double command_latency_s = 0.0;
  double encoder_resolution_rad = 0.0;  ///< 0: exact encoders
  LimitPolicy limits = LimitPolicy::Clamp;
};

struct ScrewJoint {
  std::string name;
  Eigen::Vector3d axis;   ///< unit S_i in {R} at the zero pose
  Eigen::Vector3d point;  ///< s_o,i: any point on the axis, in {R} at the zero pose (m)
  JointLimits limits;
  VelocityLoop loop;
};

/// 6 x n geometric Jacobian, rows (v, omega) as ViSP orders twists: v is the velocity of the tool
/// origin, omega the angular velocity.
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;

class ScrewChain {
 public:
  /// Throws asv::InputError for a zero or non-finite axis (axes are normalised), a non-finite
  /// point, or limits with min >= max or velocity_max <= 0.
  ScrewChain(std::vector<ScrewJoint> joints, const Pose& tool_M, std::string name = "");

  std::size_t dof() const { return joints_.size(); }
  const std::vector<ScrewJoint>& joints() const { return joints_; }
  const Pose& tool() const { return tool_; }
  const std::string& name() const { return name_; }
  const ArmPlantSettings& plant() const { return plant_; }
  /// Throws asv::InputError for a negative latency or resolution.
  void setPlant(const ArmPlantSettings& plant);
  /// No acceleration or jerk limit, velocity loop, latency or encoder resolution: a command is the
  /// joints' velocity at once (SimulatedArm's ideal arm).
  bool ideal() const;

  /// rMe(q) = D_1(q_1) ... D_n(q_n) M. Throws asv::InputError if q has the wrong size or is not finite.
  Pose forwardKinematics(const Eigen::VectorXd& q) const;
  /// Jacobian in {R}: [v; omega] of the tool origin, both expressed in {R}.
  Jacobian jacobianBase(const Eigen::VectorXd& q) const;
  /// Jacobian in the tool frame (ViSP's eJe): the same twist expressed in {T}.
  Jacobian jacobianTool(const Eigen::VectorXd& q) const;

  /// Indices of joints outside their position limits.
  std::vector<std::size_t> positionLimitViolations(const Eigen::VectorXd& q) const;

  /// Throws asv::InputError, naming `what`, unless `v` has one finite value per joint.
  void checkJoints(const Eigen::VectorXd& v, const std::string& what = "joint values") const;

 private:
  Jacobian jacobianBase(const Eigen::VectorXd& q, Pose* rMe) const;

  std::vector<ScrewJoint> joints_;
  Pose tool_;
  std::string name_;
  ArmPlantSettings plant_;
};

}  // namespace asv
