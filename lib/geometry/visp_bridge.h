// SPDX-License-Identifier: GPL-2.0-or-later
// The ONE place where asv types meet ViSP's. ViSP stores quaternions as (x, y, z, w); asv as
// (w, x, y, z). Every conversion from ViSP validates (finite, orthonormal) and throws
// asv::InputError with the offending value otherwise.
#pragma once

#include <Eigen/Core>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpPoseVector.h>
#include <visp3/core/vpQuaternionVector.h>
#include <visp3/core/vpRotationMatrix.h>
#include <visp3/core/vpThetaUVector.h>
#include <visp3/core/vpTranslationVector.h>

#include "geometry/pose.h"
#include "geometry/quaternion.h"

namespace asv::visp {

vpQuaternionVector toVisp(const Quaternion& q);
vpRotationMatrix toVispRotation(const Quaternion& q);
vpThetaUVector toVispThetaU(const Quaternion& q);
vpTranslationVector toVisp(const Eigen::Vector3d& t);
vpHomogeneousMatrix toVisp(const Pose& p);
vpPoseVector toVispPoseVector(const Pose& p);

Quaternion fromVisp(const vpQuaternionVector& q);  ///< normalised; throws if zero or non-finite
Quaternion fromVisp(const vpRotationMatrix& R);    ///< Shepperd; throws if not a rotation (1e-6)
Quaternion fromVisp(const vpThetaUVector& tu);
Eigen::Vector3d fromVisp(const vpTranslationVector& t);
Pose fromVisp(const vpHomogeneousMatrix& M);
Pose fromVisp(const vpPoseVector& p);

Eigen::Matrix3d toEigen(const vpRotationMatrix& R);
Eigen::Matrix4d toEigen(const vpHomogeneousMatrix& M);
vpRotationMatrix toVispRotation(const Eigen::Matrix3d& R);  ///< throws if R is not a rotation
vpHomogeneousMatrix toVisp(const Eigen::Matrix4d& M);        ///< throws if M is not rigid

}  // namespace asv::visp
