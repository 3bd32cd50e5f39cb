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
    if (!(l.acceleration_max >= 0.0) || !(l.jerk_max >= 0.0) || !std::isfinite(l.acceleration_max) || !std::isfinite(l.jerk_max)) {
      throw InputError(who + ": acceleration and jerk limits must be finite and >= 0 (0: none)");
    }
    const VelocityLoop& v = j.loop;
    if (!(v.time_constant_s >= 0.0) || !(v.bandwidth_hz >= 0.0) || !(v.damping > 0.0) || !std::isfinite(v.time_constant_s) ||
        !std::isfinite(v.bandwidth_hz) || !std::isfinite(v.damping)) {
      throw InputError(who + ": the velocity loop's time constant and bandwidth must be finite and >= 0, its damping > 0");
    }
    if (v.time_constant_s > 0.0 && v.bandwidth_hz > 0.0) throw InputError(who + ": a velocity loop is first order or second order, not both");
    // Integrated at 1 kHz (ArmPlant): faster loops than that are not resolved.
    if ((v.time_constant_s > 0.0 && v.time_constant_s < 2e-3) || v.bandwidth_hz > 100.0) {
      throw InputError(who + ": a velocity loop faster than the 1 kHz plant resolves (time constant >= 2 ms, bandwidth <= 100 Hz)");
    }
  }
}

void ScrewChain::setPlant(const ArmPlantSettings& plant) {
  if (!(plant.command_latency_s >= 0.0) || !std::isfinite(plant.command_latency_s) || plant.command_latency_s > 1.0) {
    throw InputError("ScrewChain: command latency must be 0..1 s");
  }
  if (!(plant.encoder_resolution_rad >= 0.0) || !std::isfinite(plant.encoder_resolution_rad) || plant.encoder_resolution_rad > 0.1) {
    throw InputError("ScrewChain: encoder resolution must be 0..0.1 rad");
  }
  plant_ = plant;
}

bool ScrewChain::ideal() const {
  if (plant_.command_latency_s > 0.0 || plant_.encoder_resolution_rad > 0.0 || plant_.limits == LimitPolicy::Abort) return false;
  for (const ScrewJoint& j : joints_) {
    if (j.limits.acceleration_max > 0.0 || j.limits.jerk_max > 0.0 || j.loop.time_constant_s > 0.0 || j.loop.bandwidth_hz > 0.0) return false;
  }
  return true;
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
