// SPDX-License-Identifier: GPL-2.0-or-later
#include "stereo/absolute_orientation.h"

#include <Eigen/Dense>
#include <cmath>

#include "geometry/error.h"

namespace asv {

AbsoluteOrientation absoluteOrientation(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  if (a.size() != b.size() || a.size() < 3) {
    throw InputError("absolute orientation: need >= 3 point pairs, got " + std::to_string(a.size()) + " and " + std::to_string(b.size()));
  }
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i].allFinite() || !b[i].allFinite()) throw InputError("absolute orientation: point " + std::to_string(i) + " is not finite");
    ca += a[i];
    cb += b[i];
  }
  const double n = static_cast<double>(a.size());
  ca /= n;
  cb /= n;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d Ca = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) {
    S += (a[i] - ca) * (b[i] - cb).transpose();
    Ca += (a[i] - ca) * (a[i] - ca).transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> spread(Ca);
  if (!(spread.eigenvalues()[1] > 1e-12 * std::max(spread.eigenvalues()[2], 1e-300))) {
    throw DegenerateError("absolute orientation: the points are collinear or coincide; the rotation about their line is unobservable");
  }
  // Horn's symmetric 4x4 matrix; its principal eigenvector is the rotation quaternion (w, x, y, z).
  const double Sxx = S(0, 0), Sxy = S(0, 1), Sxz = S(0, 2), Syx = S(1, 0), Syy = S(1, 1), Syz = S(1, 2), Szx = S(2, 0),
               Szy = S(2, 1), Szz = S(2, 2);
  Eigen::Matrix4d N;
  N << Sxx + Syy + Szz, Syz - Szy, Szx - Sxz, Sxy - Syx,  //
      Syz - Szy, Sxx - Syy - Szz, Sxy + Syx, Szx + Sxz,   //
      Szx - Sxz, Sxy + Syx, -Sxx + Syy - Szz, Syz + Szy,  //
      Sxy - Syx, Szx + Sxz, Syz + Szy, -Sxx - Syy + Szz;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(N);
  const Eigen::Vector4d q = es.eigenvectors().col(3);
  AbsoluteOrientation out;
  out.bMa.q = Quaternion(q[0], q[1], q[2], q[3]).normalized().canonical();
  out.bMa.t = cb - out.bMa.q.rotate(ca);
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += (b[i] - out.bMa.act(a[i])).squaredNorm();
  out.rms_m = std::sqrt(sum / n);
  return out;
}

}  // namespace asv
