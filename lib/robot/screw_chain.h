// SPDX-License-Identifier: GPL-2.0-or-later
// Serial arm described by screw axes (docs/math.md §1, eq 2): joint i rotates about the line through
// s_o,i along S_i (both in {R} at the zero pose); the tool pose is A_RT(q) = D_1 ... D_n M.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/pose.h"

namespace asv {

/// Position (rad) and velocity (rad/s) limits of one revolute joint.
struct JointLimits {
  double position_min = -M_PI;
  double position_max = M_PI;
  double velocity_max = 1.0;
};

struct ScrewJoint {
  std::string name;
  Eigen::Vector3d axis;   ///< unit S_i in {R} at the zero pose
  Eigen::Vector3d point;  ///< s_o,i: any point on the axis, in {R} at the zero pose (m)
  JointLimits limits;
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
};

}  // namespace asv
