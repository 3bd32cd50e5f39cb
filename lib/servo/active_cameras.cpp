// SPDX-License-Identifier: GPL-2.0-or-later
#include "servo/active_cameras.h"

#include <cmath>
#include <string>

#include "geometry/error.h"

namespace asv {

CameraMount::CameraMount(const Pose& eMc_zero, std::vector<ScrewJoint> joints) : zero_(eMc_zero) {
  if (joints.size() > 2) throw InputError("camera mount: at most 2 joints (pan, then tilt), got " + std::to_string(joints.size()));
  if (!joints.empty()) chain_.emplace(std::move(joints), eMc_zero, "camera mount");
}

Pose CameraMount::eMc(const Eigen::VectorXd& theta) const {
  if (!chain_) {
    if (theta.size() != 0) throw InputError("camera mount: a fixed camera takes no joint angles, got " + std::to_string(theta.size()));
    return zero_;
  }
  return chain_->forwardKinematics(theta);
}

Jacobian CameraMount::jacobianCamera(const Eigen::VectorXd& theta) const {
  if (!chain_) return Jacobian(6, 0);
  return chain_->jacobianTool(theta);
}

Eigen::Matrix<double, 6, 1> handTwistInCamera(const Pose& eMc, const Eigen::Matrix<double, 6, 1>& v_e) {
  const Eigen::Matrix3d cRe = eMc.rotation().transpose();
  Eigen::Matrix<double, 6, 1> v_c;
  v_c.head<3>() = cRe * (v_e.head<3>() + v_e.tail<3>().cross(eMc.t));
  v_c.tail<3>() = cRe * v_e.tail<3>();
  return v_c;
}

Eigen::VectorXd gazeRates(const CameraMount& mount, const Eigen::VectorXd& theta, const Eigen::Vector3d& cP,
                          const Eigen::Matrix<double, 6, 1>& v_hand_c, const GazeOptions& o, double dt) {
  const Eigen::Index n = static_cast<Eigen::Index>(mount.dof());
  if (n == 0) return Eigen::VectorXd();
  if (!cP.allFinite() || !(cP.z() > 1e-6)) throw DegenerateError("gaze: the target is not in front of the camera");
  const double Z = cP.z(), x = cP.x() / Z, y = cP.y() / Z;
  Eigen::Matrix<double, 2, 6> L;
  L << -1 / Z, 0, x / Z, x * y, -(1 + x * x), y,  //
      0, -1 / Z, y / Z, 1 + y * y, -x * y, -x;
  const Eigen::MatrixXd A = L * mount.jacobianCamera(theta);
  Eigen::Vector2d b = -o.gain_per_s * Eigen::Vector2d(x, y);
  if (o.feedforward) b -= L * v_hand_c;
  const Eigen::MatrixXd AtA = A.transpose() * A + o.damping * Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd rate = AtA.ldlt().solve(A.transpose() * b);
  if (!rate.allFinite()) throw DegenerateError("gaze: no joint rate centres the target");
  const std::vector<ScrewJoint>& joints = mount.chain()->joints();
  double scale = 1.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double vmax = joints[static_cast<std::size_t>(i)].limits.velocity_max;
    if (std::abs(rate[i]) > vmax) scale = std::min(scale, vmax / std::abs(rate[i]));
  }
  rate *= scale;
  for (Eigen::Index i = 0; i < n; ++i) {
    const JointLimits& l = joints[static_cast<std::size_t>(i)].limits;
    const double next = theta[i] + rate[i] * dt;
    if (next > l.position_max) rate[i] = std::max(0.0, (l.position_max - theta[i]) / dt);
    if (next < l.position_min) rate[i] = std::min(0.0, (l.position_min - theta[i]) / dt);
  }
  return rate;
}

Eigen::VectorXd gazeStep(const CameraMount& mount, const Pose& eMc, const Eigen::VectorXd& theta, const Eigen::Vector3d& cP,
                         const Eigen::Matrix<double, 6, 1>& v_e, const GazeOptions& options, double dt) {
  try {
    return gazeRates(mount, theta, cP, handTwistInCamera(eMc, v_e), options, dt);
  } catch (const DegenerateError&) {
    return Eigen::VectorXd::Zero(static_cast<Eigen::Index>(mount.dof()));  // behind the camera: hold
  }
}

Eigen::VectorXd CameraJointLayout::of(const Eigen::VectorXd& all, int camera) const {
  if (static_cast<std::size_t>(all.size()) != dof()) throw InputError("camera joints: " + std::to_string(all.size()) + " values, expected " + std::to_string(dof()));
  return camera == 1 ? Eigen::VectorXd(all.head(static_cast<Eigen::Index>(n1))) : Eigen::VectorXd(all.tail(static_cast<Eigen::Index>(n2)));
}

Eigen::VectorXd CameraJointLayout::join(const Eigen::VectorXd& camera1, const Eigen::VectorXd& camera2) const {
  Eigen::VectorXd all(camera1.size() + camera2.size());
  all << camera1, camera2;
  return all;
}

}  // namespace asv
