// SPDX-License-Identifier: GPL-2.0-or-later
// Pose A_ij = [Q, T] (eq 1): maps coordinates in frame j to frame i, [0,p_i] = Q o [0,p_j] o Q* + [0,T].
// Named by ViSP monogram in code: `Pose rMe` maps end-effector coordinates into the robot base.
#pragma once

#include <Eigen/Core>

#include "geometry/quaternion.h"

namespace asv {

class Pose {
 public:
  Quaternion q;                                   ///< unit rotation (invariant kept by all factories)
  Eigen::Vector3d t = Eigen::Vector3d::Zero();   ///< origin of frame j expressed in frame i (m)

  Pose() = default;
  /// Throws asv::InputError if q is not unit within 1e-9 or anything is not finite.
  Pose(const Quaternion& rotation, const Eigen::Vector3d& translation);

  static Pose identity() { return {}; }
  /// The screw displacement D = [Q, s - Q s Q*] of a rotation by theta about the line through
  /// `point` along `axis` (docs/math.md §1).
  static Pose screwDisplacement(const Eigen::Vector3d& axis, const Eigen::Vector3d& point, double theta);
  /// From fixed-axis XYZ Euler angles (rad) and a translation (m).
  static Pose fromEulerXYZ(const EulerXYZ& e, const Eigen::Vector3d& translation);
  /// From a 4x4 homogeneous matrix; throws asv::InputError if the rotation block is not a rotation
  /// or the last row is not (0 0 0 1).
  static Pose fromMatrix(const Eigen::Matrix4d& M);

  /// A_ik = A_ij A_jk: Q = Q_ij o Q_jk, T = Q_ij T_jk Q_ij* + T_ij.
  Pose operator*(const Pose& jk) const {  // unchecked, unlike the constructor
    Pose ik;
    ik.q = q * jk.q;
    ik.t = q.rotate(jk.t) + t;
    return ik;
  }
  /// A^-1 = [Q*, -Q* T Q].
  Pose inverse() const {
    Pose inv;
    inv.q = q.conjugate();
    inv.t = -inv.q.rotate(t);
    return inv;
  }
  /// p_i = Q p_j Q* + T.
  Eigen::Vector3d act(const Eigen::Vector3d& p_j) const { return q.rotate(p_j) + t; }
  Eigen::Matrix3d rotation() const { return q.toRotationMatrix(); }
  Eigen::Matrix4d matrix() const;
};

/// Rotation angle (rad) and translation distance (m) between two poses: the angle of a.q^-1 b.q and |a.t - b.t|.
struct PoseDistance {
  double rotation_rad = 0.0;
  double translation_m = 0.0;
};
PoseDistance distance(const Pose& a, const Pose& b);

/// The pose a fraction s in [0, 1] of the way from a to b: the translation linearly, the rotation
/// along the shorter geodesic (slerp, a.q exp(s log(a.q^-1 b.q))). s = 0 gives a, s = 1 gives b.
Pose interpolate(const Pose& a, const Pose& b, double s);

/// [v]x, the matrix with [v]x w = v x w.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

}  // namespace asv
