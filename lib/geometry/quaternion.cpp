// SPDX-License-Identifier: GPL-2.0-or-later
#include "geometry/quaternion.h"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

#include "geometry/error.h"

namespace asv {
namespace {
// Below this |theta| the series expansions are used; their first omitted terms are O(theta^4),
// i.e. below 1e-32 relative: exact in double precision.
constexpr double kSmallAngle = 1e-8;
}  // namespace

Quaternion Quaternion::fromAxisAngle(const Eigen::Vector3d& axis, double theta) {
  if (!std::isfinite(theta) || !axis.allFinite()) {
    throw InputError("Quaternion::fromAxisAngle: axis and angle must be finite");
  }
  if (theta == 0.0) return identity();
  const double n = axis.norm();
  if (n == 0.0) {
    throw InputError("Quaternion::fromAxisAngle: zero axis with nonzero angle " + std::to_string(theta));
  }
  const double s = std::sin(0.5 * theta) / n;
  return {std::cos(0.5 * theta), s * axis};
}

Quaternion Quaternion::fromRotationVector(const Eigen::Vector3d& theta_u) {
  if (!theta_u.allFinite()) throw InputError("Quaternion::fromRotationVector: rotation vector is not finite");
  const double theta2 = theta_u.squaredNorm();
  if (theta2 < kSmallAngle * kSmallAngle) {
    // cos(t/2) = 1 - t^2/8 + ..., sin(t/2)/t = 1/2 - t^2/48 + ...
    return {1.0 - theta2 / 8.0, (0.5 - theta2 / 48.0) * theta_u};
  }
  const double theta = std::sqrt(theta2);
  return {std::cos(0.5 * theta), (std::sin(0.5 * theta) / theta) * theta_u};
}

Quaternion Quaternion::fromRotationMatrix(const Eigen::Matrix3d& R, double tolerance) {
  if (!R.allFinite()) throw InputError("Quaternion::fromRotationMatrix: matrix is not finite");
  const double ortho_error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (ortho_error > tolerance || R.determinant() < 0.0) {
    std::ostringstream msg;
    msg << "Quaternion::fromRotationMatrix: not a rotation matrix (max |R^T R - I| = " << ortho_error
        << ", det = " << R.determinant() << "; expected orthonormal with det +1 within " << tolerance << ")";
    throw InputError(msg.str());
  }
  // Shepperd (1978): pivot on the largest of w^2, x^2, y^2, z^2 (through trace and diagonal).
  const double trace = R(0, 0) + R(1, 1) + R(2, 2);
  Quaternion q;
  if (trace >= R(0, 0) && trace >= R(1, 1) && trace >= R(2, 2)) {
    const double w4 = 2.0 * std::sqrt(1.0 + trace);  // 4w
    q = {0.25 * w4, (R(2, 1) - R(1, 2)) / w4, (R(0, 2) - R(2, 0)) / w4, (R(1, 0) - R(0, 1)) / w4};
  } else if (R(0, 0) >= R(1, 1) && R(0, 0) >= R(2, 2)) {
    const double x4 = 2.0 * std::sqrt(1.0 + R(0, 0) - R(1, 1) - R(2, 2));
    q = {(R(2, 1) - R(1, 2)) / x4, 0.25 * x4, (R(0, 1) + R(1, 0)) / x4, (R(0, 2) + R(2, 0)) / x4};
  } else if (R(1, 1) >= R(2, 2)) {
    const double y4 = 2.0 * std::sqrt(1.0 - R(0, 0) + R(1, 1) - R(2, 2));
    q = {(R(0, 2) - R(2, 0)) / y4, (R(0, 1) + R(1, 0)) / y4, 0.25 * y4, (R(1, 2) + R(2, 1)) / y4};
  } else {
    const double z4 = 2.0 * std::sqrt(1.0 - R(0, 0) - R(1, 1) + R(2, 2));
    q = {(R(1, 0) - R(0, 1)) / z4, (R(0, 2) + R(2, 0)) / z4, (R(1, 2) + R(2, 1)) / z4, 0.25 * z4};
  }
  return q.normalized().canonical();
}

Quaternion Quaternion::fromEulerXYZ(const EulerXYZ& e) {
  const Quaternion qx = fromAxisAngle(Eigen::Vector3d::UnitX(), e.alpha);
  const Quaternion qy = fromAxisAngle(Eigen::Vector3d::UnitY(), e.beta);
  const Quaternion qz = fromAxisAngle(Eigen::Vector3d::UnitZ(), e.gamma);
  return qz * qy * qx;
}

double Quaternion::norm() const { return std::sqrt(squaredNorm()); }

Quaternion Quaternion::inverse() const {
  const double n2 = squaredNorm();
  if (!(n2 > 0.0) || !std::isfinite(n2)) throw DegenerateError("Quaternion::inverse: zero or non-finite quaternion");
  const Quaternion c = conjugate();
  return {c.w / n2, c.x / n2, c.y / n2, c.z / n2};
}

Quaternion Quaternion::normalized() const {
  const double n = norm();
  if (!(n > 0.0) || !std::isfinite(n)) throw DegenerateError("Quaternion::normalized: zero or non-finite quaternion");
  return {w / n, x / n, y / n, z / n};
}

Quaternion Quaternion::canonical() const {
  if (w > 0.0) return *this;
  if (w < 0.0) return -*this;
  // w == 0: a rotation by exactly pi; pick the sign making the first nonzero vector entry positive.
  if (x != 0.0) return x > 0.0 ? *this : -*this;
  if (y != 0.0) return y > 0.0 ? *this : -*this;
  return z >= 0.0 ? *this : -*this;
}

Eigen::Matrix3d Quaternion::toRotationMatrix() const {
  Eigen::Matrix3d R;
  const double q0 = w, q1 = x, q2 = y, q3 = z;
  R << q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2),  //
      2 * (q1 * q2 + q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2 * (q2 * q3 - q0 * q1),    //
      2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3;
  return R;
}

AxisAngle Quaternion::toAxisAngle() const {
  const Quaternion c = canonical();
  const Eigen::Vector3d v = c.vec();
  const double s = v.norm();  // sin(theta/2)
  AxisAngle out;
  if (s == 0.0) return out;  // identity: axis arbitrary
  out.axis = v / s;
  out.angle = 2.0 * std::atan2(s, c.w);  // well conditioned both near 0 (s small) and near pi (w small)
  return out;
}

Eigen::Vector3d Quaternion::toRotationVector() const {
  const Quaternion c = canonical();
  const Eigen::Vector3d v = c.vec();
  const double s2 = v.squaredNorm();
  if (s2 < 0.25 * kSmallAngle * kSmallAngle) {
    // theta/sin(theta/2) = 2/w * (1 + s^2/(3 w^2) ... ) with s = sin(theta/2); exact to O(theta^4).
    return (2.0 / c.w) * (1.0 - s2 / (3.0 * c.w * c.w)) * v;
  }
  const double s = std::sqrt(s2);
  return (2.0 * std::atan2(s, c.w) / s) * v;
}

EulerXYZ Quaternion::toEulerXYZ() const {
  const Eigen::Matrix3d R = toRotationMatrix();
  EulerXYZ e;
  const double cos_beta = std::hypot(R(0, 0), R(1, 0));
  e.beta = std::atan2(-R(2, 0), cos_beta);
  if (cos_beta > 1e-12) {
    e.alpha = std::atan2(R(2, 1), R(2, 2));
    e.gamma = std::atan2(R(1, 0), R(0, 0));
  } else {  // gimbal lock: only alpha -+ gamma is observable; put it all in gamma
    e.alpha = 0.0;
    e.gamma = std::atan2(-R(0, 1), R(1, 1));
  }
  return e;
}

bool Quaternion::allFinite() const {
  return std::isfinite(w) && std::isfinite(x) && std::isfinite(y) && std::isfinite(z);
}

Quaternion meanRotation(const std::vector<Quaternion>& qs) {
  if (qs.empty()) throw InputError("meanRotation: no rotations to average");
  Eigen::Matrix4d S = Eigen::Matrix4d::Zero();
  for (const Quaternion& q : qs) S.noalias() += q.wxyz() * q.wxyz().transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(S);
  const Eigen::Vector4d m = es.eigenvectors().col(3);
  return Quaternion(m[0], m[1], m[2], m[3]).normalized().canonical();
}

double angularDistance(const Quaternion& a, const Quaternion& b) {
  const Quaternion d = a.conjugate() * b;
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w));
}

}  // namespace asv
