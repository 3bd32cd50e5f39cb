// SPDX-License-Identifier: GPL-2.0-or-later
#include "robot/screw_chain.h"

#include <cmath>
#include <sstream>

#include "geometry/error.h"

namespace asv {

ScrewChain::ScrewChain(std::vector<ScrewJoint> joints, const Pose& tool_M, std::string name)
    : joints_(std::move(joints)), tool_(tool_M), name_(std::move(name)) {
  if (joints_.empty()) throw InputError("ScrewChain: at least one joint is required");
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    ScrewJoint& j = joints_[i];
    const std::string who = "ScrewChain: joint " + std::to_string(i + 1) + (j.name.empty() ? "" : " (" + j.name + ")");
    if (!j.axis.allFinite() || j.axis.norm() < 1e-12) throw InputError(who + ": axis must be a finite nonzero vector");
    if (!j.point.allFinite()) throw InputError(who + ": point on the axis must be finite");
    j.axis.normalize();
    const JointLimits& l = j.limits;
    if (!std::isfinite(l.position_min) || !std::isfinite(l.position_max) || l.position_min >= l.position_max) {
      throw InputError(who + ": position limits must be finite with min < max");
    }
    if (!std::isfinite(l.velocity_max) || l.velocity_max <= 0.0) throw InputError(who + ": velocity limit must be > 0");
  }
}

void ScrewChain::checkJoints(const Eigen::VectorXd& v, const std::string& what) const {
  const std::string robot = name_.empty() ? "" : " '" + name_ + "'";
  if (static_cast<std::size_t>(v.size()) != joints_.size()) {
    throw InputError(what + ": " + std::to_string(v.size()) + " values for the " + std::to_string(joints_.size()) + "-joint robot" + robot);
  }
  if (!v.allFinite()) throw InputError(what + ": a value is NaN or infinite");
}

Pose ScrewChain::forwardKinematics(const Eigen::VectorXd& q) const {
  checkJoints(q);
  Pose acc;  // D_1 ... D_i: Q = Q_bar_i, T accumulates Q_bar_{i-1} T_i Q_bar_{i-1}* (eq 2, corrected)
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    acc = acc * Pose::screwDisplacement(joints_[i].axis, joints_[i].point, q[static_cast<Eigen::Index>(i)]);
  }
  return acc * tool_;
}

Jacobian ScrewChain::jacobianBase(const Eigen::VectorXd& q, Pose* rMe) const {
  checkJoints(q);
  const auto n = static_cast<Eigen::Index>(joints_.size());
  Eigen::Matrix3Xd axes(3, n), points(3, n);
  Pose acc;
  for (Eigen::Index i = 0; i < n; ++i) {
    const ScrewJoint& j = joints_[static_cast<std::size_t>(i)];
    // The displaced screw of joint i: its axis and point carried by D_1 ... D_{i-1}.
    axes.col(i) = acc.q.rotate(j.axis);
    points.col(i) = acc.act(j.point);
    acc = acc * Pose::screwDisplacement(j.axis, j.point, q[i]);
  }
  *rMe = acc * tool_;
  Jacobian J(6, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    J.col(i).head<3>() = axes.col(i).cross(rMe->t - points.col(i));
    J.col(i).tail<3>() = axes.col(i);
  }
  return J;
}

Jacobian ScrewChain::jacobianBase(const Eigen::VectorXd& q) const {
  Pose rMe;
  return jacobianBase(q, &rMe);
}

Jacobian ScrewChain::jacobianTool(const Eigen::VectorXd& q) const {
  Pose rMe;
  Jacobian J = jacobianBase(q, &rMe);
  const Eigen::Matrix3d eRr = rMe.rotation().transpose();
  for (Eigen::Index i = 0; i < J.cols(); ++i) {
    J.col(i).head<3>() = eRr * J.col(i).head<3>();
    J.col(i).tail<3>() = eRr * J.col(i).tail<3>();
  }
  return J;
}

std::vector<std::size_t> ScrewChain::positionLimitViolations(const Eigen::VectorXd& q) const {
  checkJoints(q);
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const double v = q[static_cast<Eigen::Index>(i)];
    if (v < joints_[i].limits.position_min || v > joints_[i].limits.position_max) out.push_back(i);
  }
  return out;
}

}  // namespace asv
