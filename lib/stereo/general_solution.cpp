// SPDX-License-Identifier: GPL-2.0-or-later
#include "stereo/general_solution.h"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

#include "geometry/error.h"
#include "geometry/units.h"
#include "stereo/kernel.h"

namespace asv {

const char* toString(StereoMethod m) {
  switch (m) {
    case StereoMethod::Paper: return "paper";
    case StereoMethod::Lsq: return "lsq";
    case StereoMethod::Optimal: return "optimal";
    case StereoMethod::Auto: return "auto";
  }
  return "?";
}

const char* toString(PointStatus s) {
  switch (s) {
    case PointStatus::Ok: return "ok";
    case PointStatus::NearSingular: return "near_singular";
    case PointStatus::RaysParallel: return "rays_parallel";
    case PointStatus::BehindCamera: return "behind_camera";
    case PointStatus::OutsideDistortion: return "outside_distortion";
    case PointStatus::InvalidInput: return "invalid_input";
  }
  return "?";
}

StereoMethod parseStereoMethod(const std::string& name) {
  for (StereoMethod m : {StereoMethod::Paper, StereoMethod::Lsq, StereoMethod::Optimal, StereoMethod::Auto}) {
    if (name == toString(m)) return m;
  }
  throw InputError("unknown stereo method '" + name + "' (expected paper, lsq, optimal or auto)");
}

StereoRig::StereoRig(const CameraModel& camera1, const CameraModel& camera2, const Pose& c2Mc1)
    : cam1_(camera1), cam2_(camera2), c2Mc1_(c2Mc1) {
  if (!(c2Mc1.t.norm() >= 1e-9)) {
    std::ostringstream msg;
    msg << "StereoRig: baseline |T_C2C1| = " << c2Mc1.t.norm() << " m; the two camera centres must be distinct";
    throw DegenerateError(msg.str());
  }
}

namespace stereo_detail {

RigConstants makeConstants(const StereoRig& rig, double near_singular_threshold) {
  if (!std::isfinite(near_singular_threshold) || near_singular_threshold < 0.0) {
    throw InputError("stereo: near-singular threshold must be finite and >= 0");
  }
  const CameraModel& c1 = rig.camera1();
  const CameraModel& c2 = rig.camera2();
  RigConstants r{};
  r.fx1 = c1.fx(); r.fy1 = c1.fy(); r.ifx1 = 1.0 / r.fx1; r.ify1 = 1.0 / r.fy1; r.u01 = c1.u0(); r.v01 = c1.v0(); r.k1 = c1.k();
  r.mu1sq = c1.mu() * c1.mu(); r.abs_k1 = std::abs(c1.k());
  r.fx2 = c2.fx(); r.fy2 = c2.fy(); r.u02 = c2.u0(); r.v02 = c2.v0(); r.k2 = c2.k();
  r.mu2sq = c2.mu() * c2.mu(); r.abs_k2 = std::abs(c2.k());
  const Eigen::Matrix3d R = rig.c2Mc1().rotation();
  const Eigen::Vector3d t = rig.c2Mc1().t;
  for (int i = 0; i < 3; ++i) {
    r.t[i] = t[i];
    for (int j = 0; j < 3; ++j) r.R[3 * i + j] = R(i, j);
  }
  const Eigen::Matrix3d tx = skew(t);
  const Eigen::Matrix3d K1inv = Eigen::Vector3d(1.0 / r.fx1, 1.0 / r.fy1, 1.0).asDiagonal();
  const Eigen::Matrix3d K2inv = Eigen::Vector3d(1.0 / r.fx2, 1.0 / r.fy2, 1.0).asDiagonal();
  Eigen::Matrix3d F = K2inv.transpose() * tx * R * K1inv;
  F /= F.norm();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.F[3 * i + j] = F(i, j);
  r.threshold = near_singular_threshold;
  r.threshold2 = near_singular_threshold * near_singular_threshold;
  return r;
}

}  // namespace stereo_detail

StereoPoint reconstruct(const StereoRig& rig, const Eigen::Vector2d& uv1, const Eigen::Vector2d& uv2,
                        const StereoOptions& options) {
  using namespace stereo_detail;
  if (!uv1.allFinite() || !uv2.allFinite()) {
    std::ostringstream msg;
    msg << "stereo: pixel coordinates must be finite, got (" << uv1.transpose() << ") and (" << uv2.transpose() << ")";
    throw InputError(msg.str());
  }
  const RigConstants r = makeConstants(rig, options.near_singular_threshold);
  double u1 = 0, v1 = 0, u2 = 0, v2 = 0;
  const bool ok1 = undistortedPixel(rig.camera1(), uv1.x(), uv1.y(), u1, v1);
  const bool ok2 = undistortedPixel(rig.camera2(), uv2.x(), uv2.y(), u2, v2);
  if (!ok1 || !ok2) {
    StereoPoint p;
    p.P_c1.setConstant(NAN);
    p.status = PointStatus::OutsideDistortion;
    p.method = options.method;
    return p;
  }
  KernelOut o{};
  switch (options.method) {
    case StereoMethod::Paper: o = solvePoint<StereoMethod::Paper, true>(r, u1, v1, u2, v2); break;
    case StereoMethod::Lsq: o = solvePoint<StereoMethod::Lsq, true>(r, u1, v1, u2, v2); break;
    case StereoMethod::Optimal: o = solvePoint<StereoMethod::Optimal, true>(r, u1, v1, u2, v2); break;
    case StereoMethod::Auto: o = solvePoint<StereoMethod::Auto, true>(r, u1, v1, u2, v2); break;
  }
  StereoPoint p;
  p.P_c1 = {o.X, o.Y, o.Z};
  p.a = o.a;
  p.b = o.b;
  p.c = o.c;
  p.conditioning = o.conditioning;
  p.status = static_cast<PointStatus>(o.status);
  p.method = options.method == StereoMethod::Auto ? (o.used_paper ? StereoMethod::Paper : StereoMethod::Lsq) : options.method;
  p.reprojection_px = {std::sqrt(o.corr1), std::sqrt(o.corr2)};
  return p;
}

}  // namespace asv
