// SPDX-License-Identifier: GPL-2.0-or-later
// Internal: the per-point stereo kernel shared by the scalar API and the batch loops. Straight-line
// code (selects, no branches on data) so that the batch loops vectorise. Not a public header.
#pragma once

#include <cmath>
#include <cstdint>

#include "stereo/general_solution.h"

namespace asv::stereo_detail {

/// Everything the kernel needs about a rig, flattened once per batch.
struct RigConstants {
  double fx1, fy1, u01, v01, k1, mu1sq, abs_k1;
  double fx2, fy2, u02, v02, k2, mu2sq, abs_k2;
  double R[9];  ///< row-major R(Q_C2C1)
  double t[3];  ///< T_C2C1 (m)
  double F[9];  ///< fundamental matrix for centred undistorted pixels: x2^T F x1 = 0, |F| = 1
  double threshold;
};

RigConstants makeConstants(const StereoRig& rig, double near_singular_threshold);

struct KernelOut {
  double X, Y, Z;            // in C1 (m)
  double a, b, c;            // eq 21 on the pixels used for the depth
  double conditioning;
  double corr1, corr2;       // Optimal/Auto: squared pixel corrections (px^2)
  std::uint8_t status;
  std::uint8_t used_paper;   // Auto: 1 if eq 21 gave the depth
};

/// One Lindstrom iteration: normals (nu2, nu1) at the current estimate, exact root of the
/// constraint along them from the measured points (x2, x1).
inline void correctionStep(const RigConstants& r, double x1, double y1, double x2, double y2, double n2x, double n2y,
                           double n1x, double n1y, double c, double& hx1, double& hy1, double& hx2, double& hy2) {
  const double* F = r.F;
  // Normals of g(x1, x2) = x2^T F x1 at the current estimate.
  const double v2x = F[0] * hx1 + F[1] * hy1 + F[2];
  const double v2y = F[3] * hx1 + F[4] * hy1 + F[5];
  const double v1x = F[0] * hx2 + F[3] * hy2 + F[6];
  const double v1y = F[1] * hx2 + F[4] * hy2 + F[7];
  // g(x - lambda nu) = c - lambda p + lambda^2 q = 0, stable smaller root.
  const double p = v2x * n2x + v2y * n2y + v1x * n1x + v1y * n1y;
  const double q = v2x * (F[0] * v1x + F[1] * v1y) + v2y * (F[3] * v1x + F[4] * v1y);
  const double disc = p * p - 4.0 * q * c;
  const double root = std::sqrt(disc > 0.0 ? disc : 0.0);
  const double den = p + (p >= 0.0 ? root : -root);
  const double lambda = den != 0.0 ? 2.0 * c / den : 0.0;
  hx1 = x1 - lambda * v1x;
  hy1 = y1 - lambda * v1y;
  hx2 = x2 - lambda * v2x;
  hy2 = y2 - lambda * v2y;
}

template <StereoMethod M>
inline KernelOut solvePoint(const RigConstants& r, double u1, double v1, double u2, double v2) {
  KernelOut o{};
  const bool finite = ((u1 - u1) + (v1 - v1) + (u2 - u2) + (v2 - v2)) == 0.0;
  // eq 4-5: undistorted pixels from the principal point.
  double x1 = u1 - r.u01, y1 = v1 - r.v01, x2 = u2 - r.u02, y2 = v2 - r.v02;
  const double rho1 = r.mu1sq * x1 * x1 + y1 * y1;
  const double rho2 = r.mu2sq * x2 * x2 + y2 * y2;
  const bool in_domain = r.abs_k1 * rho1 < 1.0 && r.abs_k2 * rho2 < 1.0;
  const double s1 = 1.0 / (1.0 - r.k1 * rho1);
  const double s2 = 1.0 / (1.0 - r.k2 * rho2);
  x1 *= s1;
  y1 *= s1;
  x2 *= s2;
  y2 *= s2;

  if constexpr (M == StereoMethod::Optimal || M == StereoMethod::Auto) {
    const double* F = r.F;
    const double n2x = F[0] * x1 + F[1] * y1 + F[2];
    const double n2y = F[3] * x1 + F[4] * y1 + F[5];
    const double n2z = F[6] * x1 + F[7] * y1 + F[8];
    const double n1x = F[0] * x2 + F[3] * y2 + F[6];
    const double n1y = F[1] * x2 + F[4] * y2 + F[7];
    const double c = x2 * n2x + y2 * n2y + n2z;
    double hx1 = x1, hy1 = y1, hx2 = x2, hy2 = y2;
    correctionStep(r, x1, y1, x2, y2, n2x, n2y, n1x, n1y, c, hx1, hy1, hx2, hy2);
    correctionStep(r, x1, y1, x2, y2, n2x, n2y, n1x, n1y, c, hx1, hy1, hx2, hy2);
    o.corr1 = (hx1 - x1) * (hx1 - x1) + (hy1 - y1) * (hy1 - y1);
    o.corr2 = (hx2 - x2) * (hx2 - x2) + (hy2 - y2) * (hy2 - y2);
    x1 = hx1;
    y1 = hy1;
    x2 = hx2;
    y2 = hy2;
  }

  // Ray of camera 1 (z = 1) carried into C2: m = R n.
  const double nx = x1 / r.fx1, ny = y1 / r.fy1;
  const double* R = r.R;
  const double m0 = R[0] * nx + R[1] * ny + R[2];
  const double m1 = R[3] * nx + R[4] * ny + R[5];
  const double m2 = R[6] * nx + R[7] * ny + R[8];
  const double tx = r.t[0], ty = r.t[1], tz = r.t[2];
  // eq 21
  o.a = r.fx2 * y2 * tx - r.fy2 * x2 * ty;
  o.b = r.fy2 * x2 * m1;
  o.c = r.fx2 * y2 * m0;
  const double den = o.b - o.c;
  // Both equations of eq 19 (MATH.md §5): z A = B.
  const double A0 = x2 * m2 - r.fx2 * m0, A1 = y2 * m2 - r.fy2 * m1;
  const double B0 = r.fx2 * tx - x2 * tz, B1 = r.fy2 * ty - y2 * tz;
  const double AA = A0 * A0 + A1 * A1;
  const double z_lsq = (A0 * B0 + A1 * B1) / AA;
  const double xc2 = z_lsq * m0 + tx, yc2 = z_lsq * m1 + ty, zc2 = z_lsq * m2 + tz;
  // Depth sensitivity to camera-2 pixels: eq 21 |grad z| = sqrt(fy2^2 yc2^2 + fx2^2 xc2^2)/|b-c|,
  // Lsq |grad z| = zc2/|A|; conditioning = Lsq / eq 21.
  const double g21 = std::sqrt(r.fy2 * r.fy2 * yc2 * yc2 + r.fx2 * r.fx2 * xc2 * xc2);
  o.conditioning = std::abs(zc2 * den) / (std::sqrt(AA) * g21);
  const bool near_singular = !(o.conditioning >= r.threshold);

  double z;
  if constexpr (M == StereoMethod::Paper) {
    z = o.a / den;
  } else if constexpr (M == StereoMethod::Auto) {
    o.used_paper = near_singular ? 0 : 1;
    z = near_singular ? z_lsq : o.a / den;
  } else {
    z = z_lsq;
  }
  o.X = nx * z;
  o.Y = ny * z;
  o.Z = z;

  // Rays parallel: |m x d2| <= 1e-10 |m| |d2| with d2 = (x2/fx2, y2/fy2, 1).
  const double d2x = x2 / r.fx2, d2y = y2 / r.fy2;
  const double cx = m1 - m2 * d2y, cy = m2 * d2x - m0, cz = m0 * d2y - m1 * d2x;
  const double cross2 = cx * cx + cy * cy + cz * cz;
  const double norms2 = (m0 * m0 + m1 * m1 + m2 * m2) * (d2x * d2x + d2y * d2y + 1.0);
  const bool parallel = !(cross2 > 1e-20 * norms2);
  // Judged on the least-squares depth, which stays defined on eq 21's singular plane.
  const bool behind = !(z_lsq > 0.0) || !(zc2 > 0.0);

  o.status = !finite      ? std::uint8_t(PointStatus::InvalidInput)
             : !in_domain ? std::uint8_t(PointStatus::OutsideDistortion)
             : parallel   ? std::uint8_t(PointStatus::RaysParallel)
             : behind     ? std::uint8_t(PointStatus::BehindCamera)
             : near_singular ? std::uint8_t(PointStatus::NearSingular)
                             : std::uint8_t(PointStatus::Ok);
  return o;
}

}  // namespace asv::stereo_detail
