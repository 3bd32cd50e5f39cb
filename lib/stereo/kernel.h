// SPDX-License-Identifier: GPL-2.0-or-later
// Internal: the per-point stereo kernel shared by the scalar API and the batch loops. Straight-line
// code (selects, no branches on data) so that the batch loops vectorise. Not a public header.
#pragma once

#include <cmath>
#include <cstdint>

#include "stereo/general_solution.h"

namespace asv::stereo_detail {

/// Everything the kernel needs about a rig, flattened once per batch.
#define ASV_KERNEL_INLINE inline __attribute__((always_inline))

/// Everything the kernel needs about a rig, flattened once per batch.
struct RigConstants {
  double fx1, fy1, ifx1, ify1, u01, v01, k1, mu1sq, abs_k1;
  double fx2, fy2, u02, v02, k2, mu2sq, abs_k2;
  double R[9];  ///< row-major R(Q_C2C1)
  double t[3];  ///< T_C2C1 (m)
  double F[9];  ///< fundamental matrix for centred undistorted pixels: x2^T F x1 = 0, |F| = 1
  double threshold, threshold2;
};

RigConstants makeConstants(const StereoRig& rig, double near_singular_threshold);

/// A lens-model camera's distorted pixel as the undistorted pixel the kernel reads with k = 0:
/// (u0 + fx x, v0 + fy y) of the undistorted normalised ray. Other cameras: the pixel itself.
/// False (outputs NaN) where the lens's inverse fails or the pixel is not finite.
inline bool undistortedPixel(const CameraModel& c, double u, double v, double& uu, double& vu) {
  if (!c.hasLens()) {
    uu = u;
    vu = v;
    return true;
  }
  Eigen::Vector2d xn;
  if (!c.tryUndistortToNormalized({u, v}, xn)) {
    uu = vu = NAN;
    return false;
  }
  uu = c.u0() + c.fx() * xn.x();
  vu = c.v0() + c.fy() * xn.y();
  return true;
}

struct KernelOut {
  double X, Y, Z;            // in C1 (m)
  double a, b, c;            // eq 21 on the (undistorted, possibly corrected) pixels used for the depth
  double conditioning;
  double corr1, corr2;       // Optimal/Auto: squared pixel corrections (px^2)
  std::uint8_t status;
  std::uint8_t used_paper;   // Auto: 1 if eq 21 gave the depth
};

/// Symmetric 2x2 (s00, s01, s11): the covariance that pixel noise takes after undistortion.
struct Cov2 {
  double s00, s01, s11;
};

/// One Lindstrom (2010) iteration, generalised to anisotropic noise: normals of g = x2^T F x1 at the
/// current estimate, mapped through each image's noise covariance (the metric in which the
/// correction is minimal), then the exact root of g along them from the measured points.
ASV_KERNEL_INLINE void correctionStep(const double* F, double x1, double y1, double x2, double y2, double n2x,
                                      double n2y, double n1x, double n1y, double c, const Cov2& S1, const Cov2& S2,
                                      double& hx1, double& hy1, double& hx2, double& hy2) {
  const double v2x = F[0] * hx1 + F[1] * hy1 + F[2];
  const double v2y = F[3] * hx1 + F[4] * hy1 + F[5];
  const double v1x = F[0] * hx2 + F[3] * hy2 + F[6];
  const double v1y = F[1] * hx2 + F[4] * hy2 + F[7];
  const double d2x = S2.s00 * v2x + S2.s01 * v2y, d2y = S2.s01 * v2x + S2.s11 * v2y;
  const double d1x = S1.s00 * v1x + S1.s01 * v1y, d1y = S1.s01 * v1x + S1.s11 * v1y;
  // g(x - lambda d) = c - lambda p + lambda^2 q = 0; the stable smaller root.
  const double p = d2x * n2x + d2y * n2y + d1x * n1x + d1y * n1y;
  const double q = d2x * (F[0] * d1x + F[1] * d1y) + d2y * (F[3] * d1x + F[4] * d1y);
  const double disc = p * p - 4.0 * q * c;
  const double root = std::sqrt(disc > 0.0 ? disc : 0.0);
  const double den = p + (p >= 0.0 ? root : -root);
  const double lambda = den != 0.0 ? 2.0 * c / den : 0.0;
  hx1 = x1 - lambda * d1x;
  hy1 = y1 - lambda * d1y;
  hx2 = x2 - lambda * d2x;
  hy2 = y2 - lambda * d2y;
}

/// J J^T for the Jacobian of eq 4-5's undistortion at raw centred (x, y) with s = 1 / d:
/// J = s I + 2 k s^2 (x, y)^T (mu^2 x, y).
ASV_KERNEL_INLINE Cov2 undistortionCovariance(double x, double y, double s, double k, double mu2) {
  const double g = 2.0 * k * s * s;
  const double j00 = s + g * x * mu2 * x, j01 = g * x * y, j10 = g * y * mu2 * x, j11 = s + g * y * y;
  return {j00 * j00 + j01 * j01, j00 * j10 + j01 * j11, j10 * j10 + j11 * j11};
}

/// Optimal and Auto: the pixels undistorted (Euclidean, one division for both), then Lindstrom's
/// niter2 moves them onto the epipolar constraint; d1 = d2 = 1 after.
template <bool kDiagnostics, bool kPinhole>
ASV_KERNEL_INLINE void optimalCorrection(const RigConstants& r, double& x1, double& y1, double& x2, double& y2, double& d1, double& d2, KernelOut& o) {
  const double inv = kPinhole ? 1.0 : 1.0 / (d1 * d2);
  const double s1 = d2 * inv, s2 = d1 * inv;
  // The noise is in the distorted pixels: its covariance after undistortion sets the metric.
  const Cov2 S1 = kPinhole ? Cov2{1.0, 0.0, 1.0} : undistortionCovariance(x1, y1, s1, r.k1, r.mu1sq);
  const Cov2 S2 = kPinhole ? Cov2{1.0, 0.0, 1.0} : undistortionCovariance(x2, y2, s2, r.k2, r.mu2sq);
  x1 *= s1; y1 *= s1; x2 *= s2; y2 *= s2;
  d1 = 1.0; d2 = 1.0;
  const double* F = r.F;
  const double n2x = F[0] * x1 + F[1] * y1 + F[2];
  const double n2y = F[3] * x1 + F[4] * y1 + F[5];
  const double n2z = F[6] * x1 + F[7] * y1 + F[8];
  const double n1x = F[0] * x2 + F[3] * y2 + F[6];
  const double n1y = F[1] * x2 + F[4] * y2 + F[7];
  const double c = x2 * n2x + y2 * n2y + n2z;
  double hx1 = x1, hy1 = y1, hx2 = x2, hy2 = y2;
  correctionStep(F, x1, y1, x2, y2, n2x, n2y, n1x, n1y, c, S1, S2, hx1, hy1, hx2, hy2);
  correctionStep(F, x1, y1, x2, y2, n2x, n2y, n1x, n1y, c, S1, S2, hx1, hy1, hx2, hy2);
  if constexpr (kDiagnostics) {
    o.corr1 = (hx1 - x1) * (hx1 - x1) + (hy1 - y1) * (hy1 - y1);
    o.corr2 = (hx2 - x2) * (hx2 - x2) + (hy2 - y2) * (hy2 - y2);
  }
  x1 = hx1; y1 = hy1; x2 = hx2; y2 = hy2;
}

/// One point. kDiagnostics = false computes only X, Y, Z (and what Auto needs to choose), with a
/// single division for Paper/Lsq: the undistortion factors are carried homogeneously.
/// kPinhole = true when both cameras' k are 0 (undistorted pixels, as a lens model's are after its
/// inverse): the same answer without the undistortion's arithmetic (d = 1, identity covariances).
/// One body of straight-line arithmetic on purpose (about 80 lines): the batch loop vectorises it
/// whole, and its terms (a', b', c', A', B', Q) are shared by the depth and the diagnostics.
template <StereoMethod M, bool kDiagnostics, bool kPinhole = false>
ASV_KERNEL_INLINE KernelOut solvePoint(const RigConstants& r, double u1, double v1, double u2, double v2) {
  KernelOut o{};
  // Pixels from the principal point (distorted); eq 4-5: undistorted = (x, y) / d.
  double x1 = u1 - r.u01, y1 = v1 - r.v01, x2 = u2 - r.u02, y2 = v2 - r.v02;
  const double rho1 = kPinhole ? 0.0 : r.mu1sq * x1 * x1 + y1 * y1;
  const double rho2 = kPinhole ? 0.0 : r.mu2sq * x2 * x2 + y2 * y2;
  double d1 = kPinhole ? 1.0 : 1.0 - r.k1 * rho1, d2 = kPinhole ? 1.0 : 1.0 - r.k2 * rho2;

  if constexpr (M == StereoMethod::Optimal || M == StereoMethod::Auto) optimalCorrection<kDiagnostics, kPinhole>(r, x1, y1, x2, y2, d1, d2, o);
  // Camera 1's ray, homogeneous: n' = d1 (x_u1 / fx1, y_u1 / fy1, 1); m' = R n' (in C2).
  const double nx = x1 * r.ifx1, ny = y1 * r.ify1;
  const double* R = r.R;
  const double m0 = R[0] * nx + R[1] * ny + R[2] * d1;
  const double m1 = R[3] * nx + R[4] * ny + R[5] * d1;
  const double m2 = R[6] * nx + R[7] * ny + R[8] * d1;
  const double tx = r.t[0], ty = r.t[1], tz = r.t[2];
  // eq 21 scaled by d2 (numerator) and d1 d2 (denominator): z = d1 a' / den'.
  const double a_h = r.fx2 * y2 * tx - r.fy2 * x2 * ty;
  const double b_h = r.fy2 * x2 * m1, c_h = r.fx2 * y2 * m0;
  const double den_h = b_h - c_h;
  // Both equations of eq 19 (docs/math.md §5) scaled by d1 d2: z A' = d1 B'; z = d1 (A'.B') / (A'.A').
  const double A0 = x2 * m2 - r.fx2 * d2 * m0, A1 = y2 * m2 - r.fy2 * d2 * m1;
  const double B0 = r.fx2 * d2 * tx - x2 * tz, B1 = r.fy2 * d2 * ty - y2 * tz;
  const double num_l = A0 * B0 + A1 * B1, den_l = A0 * A0 + A1 * A1;

  // Conditioning = (Lsq depth sensitivity to camera-2 pixels) / (eq 21's):
  //   |z_c2 (b - c)| / (|A| sqrt(fy2^2 y_c2^2 + fx2^2 x_c2^2)), scale-free, so evaluated on
  //   Q = den_l * P_c2 = num_l m' + den_l t and the homogeneous terms.
  bool near_singular = false;
  double g21_2 = 0.0, qz = 0.0;
  if constexpr (kDiagnostics || M == StereoMethod::Auto || M == StereoMethod::Paper) {
    const double qx = num_l * m0 + den_l * tx, qy = num_l * m1 + den_l * ty;
    qz = num_l * m2 + den_l * tz;
    g21_2 = r.fy2 * r.fy2 * qy * qy + r.fx2 * r.fx2 * qx * qx;
    const double lhs = qz * den_h * qz * den_h;
    near_singular = !(lhs >= r.threshold2 * den_l * g21_2);
  }

  double num, den;
  if constexpr (M == StereoMethod::Paper) {
    num = a_h; den = den_h;
  } else if constexpr (M == StereoMethod::Auto) {
    num = near_singular ? num_l : a_h;
    den = near_singular ? den_l : den_h;
  } else {
    num = num_l; den = den_l;
  }
  const double w = num / den;
  o.X = nx * w;
  o.Y = ny * w;
  o.Z = d1 * w;

  if constexpr (kDiagnostics) {
    const double finite_sum = (u1 - u1) + (v1 - v1) + (u2 - u2) + (v2 - v2);
    const bool finite = finite_sum == 0.0;
    const bool in_domain = r.abs_k1 * rho1 < 1.0 && r.abs_k2 * rho2 < 1.0;
    const double dd = d1 * d2;
    o.a = a_h / d2;
    o.b = b_h / dd;
    o.c = c_h / dd;
    o.conditioning = std::abs(qz * den_h) / (std::sqrt(den_l) * std::sqrt(g21_2));
    if constexpr (M == StereoMethod::Auto) o.used_paper = near_singular ? 0 : 1;
    // Rays parallel: |m' x d2'| <= 1e-10 |m'| |d2'| with d2' = (x2 / fx2, y2 / fy2, d2).
    const double ex = x2 / r.fx2, ey = y2 / r.fy2;
    const double cx = m1 * d2 - m2 * ey, cy = m2 * ex - m0 * d2, cz = m0 * ey - m1 * ex;
    const double cross2 = cx * cx + cy * cy + cz * cz;
    const double norms2 = (m0 * m0 + m1 * m1 + m2 * m2) * (ex * ex + ey * ey + d2 * d2);
    const bool parallel = !(cross2 > 1e-20 * norms2);
    // Judged on the least-squares depth, which stays defined on eq 21's singular plane
    // (z_lsq = d1 num_l / den_l with d1 > 0, den_l > 0; z_c2 = qz / den_l).
    const bool behind = !(num_l * d1 > 0.0) || !(qz > 0.0);
    o.status = !finite      ? std::uint8_t(PointStatus::InvalidInput)
               : !in_domain ? std::uint8_t(PointStatus::OutsideDistortion)
               : parallel   ? std::uint8_t(PointStatus::RaysParallel)
               : behind     ? std::uint8_t(PointStatus::BehindCamera)
               : near_singular ? std::uint8_t(PointStatus::NearSingular)
                               : std::uint8_t(PointStatus::Ok);
  }
  return o;
}

}  // namespace asv::stereo_detail
