// SPDX-License-Identifier: GPL-2.0-or-later
// Quaternion algebra of the paper (docs/math.md §0): Q = (w, x, y, z) = q0 + q, product (A1),
// conjugate, rotation of vectors, screw axis + angle, rotation matrix (Shepperd), fixed-axis XYZ
// Euler angles. Scalar first everywhere in asv; ViSP's (x, y, z, w) appears only in visp_bridge.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace asv {

/// Unit screw axis S and angle theta (rad) of a rotation: Q = cos(theta/2) + sin(theta/2) S.
struct AxisAngle {
  Eigen::Vector3d axis{0.0, 0.0, 1.0};  ///< unit vector; arbitrary (+z) when theta == 0
  double angle = 0.0;                   ///< theta in [0, pi]
};

/// Fixed-axis XYZ Euler angles (rad): R = Rz(gamma) Ry(beta) Rx(alpha) (docs/math.md §0).
struct EulerXYZ {
  double alpha = 0.0;  ///< about fixed x
  double beta = 0.0;   ///< about fixed y
  double gamma = 0.0;  ///< about fixed z
};

/// A quaternion q0 + (q1, q2, q3). Not necessarily unit: the rotation helpers say when they
/// require it. Rotations use unit quaternions; Q and -Q are the same rotation.
class Quaternion {
 public:
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;

  constexpr Quaternion() = default;
  constexpr Quaternion(double w_, double x_, double y_, double z_) : w(w_), x(x_), y(y_), z(z_) {}
  Quaternion(double scalar, const Eigen::Vector3d& vec) : w(scalar), x(vec.x()), y(vec.y()), z(vec.z()) {}

  static constexpr Quaternion identity() { return {1.0, 0.0, 0.0, 0.0}; }

  /// Q = cos(theta/2) + sin(theta/2) S (eq 1). `axis` need not be unit; throws asv::InputError if
  /// it is zero (or not finite) while theta != 0.
  static Quaternion fromAxisAngle(const Eigen::Vector3d& axis, double theta);
  /// From the rotation vector theta*u (ViSP's theta-u); exact series near 0.
  static Quaternion fromRotationVector(const Eigen::Vector3d& theta_u);
  /// Shepperd's method: picks the largest of 4w^2, 4x^2, 4y^2, 4z^2 as pivot, so it is accurate
  /// for every rotation, pi included. Returns w >= 0. Throws asv::InputError if R is not a rotation
  /// (|R^T R - I| > `tolerance` or det R < 0), or not finite.
  static Quaternion fromRotationMatrix(const Eigen::Matrix3d& R, double tolerance = 1e-6);
  /// R = Rz(gamma) Ry(beta) Rx(alpha).
  static Quaternion fromEulerXYZ(const EulerXYZ& e);

  Eigen::Vector3d vec() const { return {x, y, z}; }
  Eigen::Vector4d wxyz() const { return {w, x, y, z}; }

  /// (A1): a o b = [a0 b0 - a.b, a0 b + b0 a + a x b].
  Quaternion operator*(const Quaternion& b) const {
    return {w * b.w - x * b.x - y * b.y - z * b.z,  //
            w * b.x + b.w * x + (y * b.z - z * b.y),  //
            w * b.y + b.w * y + (z * b.x - x * b.z),  //
            w * b.z + b.w * z + (x * b.y - y * b.x)};
  }
  Quaternion operator-() const { return {-w, -x, -y, -z}; }
  /// Q* = [q0, -q].
  Quaternion conjugate() const { return {w, -x, -y, -z}; }
  double squaredNorm() const { return w * w + x * x + y * y + z * z; }
  double norm() const;
  /// Q^-1 = Q* / |Q|^2; throws asv::DegenerateError for the zero quaternion.
  Quaternion inverse() const;
  /// Q / |Q|; throws asv::DegenerateError for the zero (or non-finite) quaternion.
  Quaternion normalized() const;
  /// The representative of the same rotation with w >= 0 (for w == 0, first nonzero of x,y,z > 0).
  Quaternion canonical() const;

  /// Q o [0, v] o Q* for a unit Q, evaluated without building the products:
  /// v + 2w (q x v) + 2 q x (q x v).
  Eigen::Vector3d rotate(const Eigen::Vector3d& v) const {
    const Eigen::Vector3d q = vec();
    const Eigen::Vector3d t = 2.0 * q.cross(v);
    return v + w * t + q.cross(t);
  }
  /// The matrix of docs/math.md §0 (r_ij row by row); Q must be unit.
  Eigen::Matrix3d toRotationMatrix() const;
  /// Screw axis and angle in [0, pi], via atan2 (accurate near 0 and near pi). Unit Q required.
  AxisAngle toAxisAngle() const;
  /// theta * S with theta in [0, pi] (the shorter way); exact series near 0.
  Eigen::Vector3d toRotationVector() const;
  /// Inverse of fromEulerXYZ; at gimbal lock (beta = +-pi/2) sets alpha = 0.
  EulerXYZ toEulerXYZ() const;

  bool allFinite() const;
};

/// The average rotation of unit quaternions: the principal eigenvector of sum q q^T (sign-blind,
/// Markley et al. 2007). Throws asv::InputError for an empty list.
Quaternion meanRotation(const std::vector<Quaternion>& qs);

/// Rotation angle in [0, pi] between two unit quaternions (the angle of a^-1 b).
double angularDistance(const Quaternion& a, const Quaternion& b);

}  // namespace asv
