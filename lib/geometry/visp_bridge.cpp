// SPDX-License-Identifier: GPL-2.0-or-later
#include "geometry/visp_bridge.h"

#include <cmath>

#include "geometry/error.h"

namespace asv::visp {

vpQuaternionVector toVisp(const Quaternion& q) { return vpQuaternionVector(q.x, q.y, q.z, q.w); }

vpRotationMatrix toVispRotation(const Quaternion& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  vpRotationMatrix out;
  for (unsigned i = 0; i < 3; ++i)
    for (unsigned j = 0; j < 3; ++j) out[i][j] = R(i, j);
  return out;
}

vpThetaUVector toVispThetaU(const Quaternion& q) {
  const Eigen::Vector3d r = q.toRotationVector();
  return vpThetaUVector(r.x(), r.y(), r.z());
}

vpTranslationVector toVisp(const Eigen::Vector3d& t) { return vpTranslationVector(t.x(), t.y(), t.z()); }

vpHomogeneousMatrix toVisp(const Pose& p) { return vpHomogeneousMatrix(toVisp(p.t), toVispRotation(p.q)); }

vpPoseVector toVispPoseVector(const Pose& p) {
  const Eigen::Vector3d r = p.q.toRotationVector();
  return vpPoseVector(p.t.x(), p.t.y(), p.t.z(), r.x(), r.y(), r.z());
}

Quaternion fromVisp(const vpQuaternionVector& q) {
  const Quaternion out(q.w(), q.x(), q.y(), q.z());
  if (!out.allFinite()) throw InputError("vpQuaternionVector is not finite");
  return out.normalized();
}

Quaternion fromVisp(const vpRotationMatrix& R) { return Quaternion::fromRotationMatrix(toEigen(R)); }

Quaternion fromVisp(const vpThetaUVector& tu) { return Quaternion::fromRotationVector({tu[0], tu[1], tu[2]}); }

Eigen::Vector3d fromVisp(const vpTranslationVector& t) {
  Eigen::Vector3d out(t[0], t[1], t[2]);
  if (!out.allFinite()) throw InputError("vpTranslationVector is not finite");
  return out;
}

Pose fromVisp(const vpHomogeneousMatrix& M) { return Pose::fromMatrix(toEigen(M)); }

Pose fromVisp(const vpPoseVector& p) {
  const Eigen::Vector3d t(p[0], p[1], p[2]);
  const Eigen::Vector3d tu(p[3], p[4], p[5]);
  if (!t.allFinite() || !tu.allFinite()) throw InputError("vpPoseVector is not finite");
  return {Quaternion::fromRotationVector(tu).normalized(), t};
}

Eigen::Matrix3d toEigen(const vpRotationMatrix& R) {
  Eigen::Matrix3d out;
  for (unsigned i = 0; i < 3; ++i)
    for (unsigned j = 0; j < 3; ++j) out(i, j) = R[i][j];
  return out;
}

Eigen::Matrix4d toEigen(const vpHomogeneousMatrix& M) {
  Eigen::Matrix4d out;
  for (unsigned i = 0; i < 4; ++i)
    for (unsigned j = 0; j < 4; ++j) out(i, j) = M[i][j];
  return out;
}

vpRotationMatrix toVispRotation(const Eigen::Matrix3d& R) { return toVispRotation(Quaternion::fromRotationMatrix(R)); }

vpHomogeneousMatrix toVisp(const Eigen::Matrix4d& M) { return toVisp(Pose::fromMatrix(M)); }

}  // namespace asv::visp
