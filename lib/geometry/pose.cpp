// SPDX-License-Identifier: GPL-2.0-or-later
#include "geometry/pose.h"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

#include "geometry/error.h"

namespace asv {

Pose::Pose(const Quaternion& rotation, const Eigen::Vector3d& translation) : q(rotation), t(translation) {
  if (!q.allFinite() || !t.allFinite()) throw InputError("Pose: rotation or translation is not finite");
  if (std::abs(q.norm() - 1.0) > 1e-9) {
    std::ostringstream msg;
    msg << "Pose: quaternion must be unit, |Q| = " << q.norm();
    throw InputError(msg.str());
  }
}

Pose Pose::screwDisplacement(const Eigen::Vector3d& axis, const Eigen::Vector3d& point, double theta) {
  Pose d;
  d.q = Quaternion::fromAxisAngle(axis, theta);
  d.t = point - d.q.rotate(point);
  return d;
}

Pose Pose::fromEulerXYZ(const EulerXYZ& e, const Eigen::Vector3d& translation) {
  return {Quaternion::fromEulerXYZ(e), translation};
}

Pose Pose::fromMatrix(const Eigen::Matrix4d& M) {
  if (!M.allFinite()) throw InputError("Pose::fromMatrix: matrix is not finite");
  if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-12) {
    throw InputError("Pose::fromMatrix: last row of a homogeneous matrix must be (0 0 0 1)");
  }
  return {Quaternion::fromRotationMatrix(M.topLeftCorner<3, 3>()), M.topRightCorner<3, 1>()};
}

Eigen::Matrix4d Pose::matrix() const {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = rotation();
  M.topRightCorner<3, 1>() = t;
  return M;
}

PoseDistance distance(const Pose& a, const Pose& b) {
  return {angularDistance(a.q, b.q), (a.t - b.t).norm()};
}

Pose interpolate(const Pose& a, const Pose& b, double s) {
  if (s == 0.0 || (a.t == b.t && a.q.wxyz() == b.q.wxyz())) return a;  // exactly a: a still scene stays bit-identical
  if (s == 1.0) return b;
  Pose out;
  out.q = (a.q * Quaternion::fromRotationVector(s * (a.q.conjugate() * b.q).toRotationVector())).normalized();
  out.t = (1.0 - s) * a.t + s * b.t;
  return out;
}

}  // namespace asv
