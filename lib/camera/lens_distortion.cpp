// SPDX-License-Identifier: GPL-2.0-or-later
#include "camera/lens_distortion.h"

#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "geometry/error.h"

namespace asv {
namespace {
constexpr double kScanLimit = 20.0;  // normalised radius (87 deg off axis): the scan for a fold stops here

/// Radial factor g(r^2) = n / d and its derivative dg/d(r^2); d is returned for the domain check.
struct Radial {
  double g, dg, den;
};

Radial radial(const std::array<double, 8>& c, double r2) {
  const double r4 = r2 * r2, r6 = r4 * r2;
  const double n = 1.0 + c[0] * r2 + c[1] * r4 + c[4] * r6;
  const double d = 1.0 + c[5] * r2 + c[6] * r4 + c[7] * r6;
  const double dn = c[0] + 2.0 * c[1] * r2 + 3.0 * c[4] * r4;
  const double dd = c[5] + 2.0 * c[6] * r2 + 3.0 * c[7] * r4;
  return {n / d, (dn * d - n * dd) / (d * d), d};
}

/// d/dr of r g(r^2) is g + 2 r^2 g'; the map is one-to-one while it stays > 0 (and d > 0).
bool increasing(const std::array<double, 8>& c, double r) {
  const Radial q = radial(c, r * r);
  return q.den > 0.0 && q.g + 2.0 * r * r * q.dg > 0.0;
}

double findFoldRadius(const std::array<double, 8>& c) {
  double r = 0.0;
  while (r < kScanLimit) {
    const double next = r + 2e-3 * (1.0 + r);
    if (!increasing(c, next)) {
      double lo = r, hi = next;  // bisection to 1e-12
      while (hi - lo > 1e-12) {
        const double mid = 0.5 * (lo + hi);
        (increasing(c, mid) ? lo : hi) = mid;
      }
      return lo;
    }
    r = next;
  }
  return 1e300;
}
/// Least squares of r_u / r_d - 1 on r_d^2 .. r_d^8 over 200 undistorted radii up to the fold (or
/// 1.2, 50 deg off axis, where cameras with these models image): the start of undistortMany, not its
/// answer, so its error only costs speed (a point it starts too far from goes to the careful inverse).
std::array<double, 4> fitRadialInverse(const std::array<double, 8>& c, double fold_radius) {
  const double top = std::min(1.2, 0.999 * fold_radius);
  Eigen::Matrix<double, 200, 4> A;
  Eigen::Matrix<double, 200, 1> b;
  for (int i = 0; i < 200; ++i) {
    const double ru = top * (i + 1) / 200.0, rd = ru * radial(c, ru * ru).g, rd2 = rd * rd;
    A.row(i) << rd2, rd2 * rd2, rd2 * rd2 * rd2, rd2 * rd2 * rd2 * rd2;
    b[i] = ru / rd - 1.0;
  }
  const Eigen::Vector4d a = A.colPivHouseholderQr().solve(b);
  return {a[0], a[1], a[2], a[3]};
}
}  // namespace

const char* toString(DistortionModel m) {
  switch (m) {
    case DistortionModel::None: return "none";
    case DistortionModel::Paper: return "paper";
    case DistortionModel::BrownConrady: return "brown_conrady";
    case DistortionModel::Rational: return "rational";
  }
  return "none";
}

DistortionModel parseDistortionModel(const std::string& name, const std::string& where) {
  for (const DistortionModel m : {DistortionModel::None, DistortionModel::Paper, DistortionModel::BrownConrady, DistortionModel::Rational}) {
    if (name == toString(m)) return m;
  }
  throw InputError(where + ": unknown distortion model '" + name + "' (expected none, paper, brown_conrady or rational)");
}

LensDistortion::LensDistortion(DistortionModel model, const Eigen::VectorXd& coefficients) : model_(model) {
  const Eigen::Index n = coefficients.size();
  std::ostringstream msg;
  if (model == DistortionModel::Paper) msg << "the paper's model is CameraModel's k, not a lens model";
  else if (model == DistortionModel::None && n != 0) msg << "model none takes no coefficients, got " << n;
  else if (model == DistortionModel::BrownConrady && n != 4 && n != 5) msg << "brown_conrady takes 4 or 5 coefficients (k1 k2 p1 p2 [k3]), got " << n;
  else if (model == DistortionModel::Rational && n != 5 && n != 8) msg << "rational takes 8 coefficients (k1 k2 p1 p2 k3 k4 k5 k6), got " << n;
  else if (!coefficients.allFinite()) msg << "coefficients must be finite, got [" << coefficients.transpose() << "]";
  if (!msg.str().empty()) throw InputError("lens distortion: " + msg.str());
  for (Eigen::Index i = 0; i < n; ++i) c_[static_cast<std::size_t>(i)] = coefficients[i];
  if (model != DistortionModel::None) {
    fold_radius_ = findFoldRadius(c_);
    inverse_ = fitRadialInverse(c_, fold_radius_);
  }
}

Eigen::VectorXd LensDistortion::coefficients() const {
  const int n = model_ == DistortionModel::Rational ? 8 : model_ == DistortionModel::BrownConrady ? 5 : 0;
  Eigen::VectorXd out(n);
  for (int i = 0; i < n; ++i) out[i] = c_[static_cast<std::size_t>(i)];
  return out;
}

Eigen::Vector2d LensDistortion::distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* J) const { return distortNormalized(c_, xy, J); }

Eigen::Vector2d distortNormalized(const std::array<double, 8>& c_, const Eigen::Vector2d& xy, Eigen::Matrix2d* J) {
  const double x = xy.x(), y = xy.y(), r2 = x * x + y * y;
  const double p1 = c_[2], p2 = c_[3];
  const Radial q = radial(c_, r2);
  Eigen::Vector2d out(x * q.g + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
                            y * q.g + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y);
  if (J) {
    const double cross = 2.0 * x * y * q.dg + 2.0 * p1 * x + 2.0 * p2 * y;
    (*J) << q.g + 2.0 * x * x * q.dg + 2.0 * p1 * y + 6.0 * p2 * x, cross,  //
        cross, q.g + 2.0 * y * y * q.dg + 6.0 * p1 * y + 2.0 * p2 * x;
  }
  return out;
}

bool LensDistortion::undistort(const Eigen::Vector2d& xd, Eigen::Vector2d& xy, double tolerance) const noexcept {
  if (!xd.allFinite()) return false;
  if (model_ == DistortionModel::None) {
    xy = xd;
    return true;
  }
  const double limit2 = fold_radius_ * fold_radius_;
  // Start from the radial-only inverse's first step: x0 = xd / g(|xd|^2) (xd itself past the fold).
  const Radial q0 = radial(c_, xd.squaredNorm());
  Eigen::Vector2d x = q0.g > 0.1 && xd.squaredNorm() < limit2 ? Eigen::Vector2d(xd / q0.g) : xd;
  if (x.squaredNorm() >= limit2) x *= 0.5 * fold_radius_ / x.norm();
  Eigen::Matrix2d J;
  Eigen::Vector2d e = distort(x, &J) - xd;
  for (int it = 0; it < 50 && e.norm() > tolerance; ++it) {
    const double det = J.determinant();
    if (!(det > 0.0)) return false;
    const Eigen::Vector2d step = J.inverse() * e;
    // Backtrack: the step must lower the residual and stay on this side of the fold.
    double s = 1.0;
    Eigen::Vector2d trial = x - step, e_trial = e;
    Eigen::Matrix2d J_trial;
    for (int b = 0; b < 30; ++b, s *= 0.5, trial = x - s * step) {
      if (trial.squaredNorm() >= limit2) continue;
      e_trial = distort(trial, &J_trial) - xd;
      if (e_trial.norm() < e.norm()) break;
    }
    if (!(e_trial.norm() < e.norm()) || trial.squaredNorm() >= limit2) return false;
    x = trial;
    e = e_trial;
    J = J_trial;
  }
  if (!(e.norm() <= tolerance) || !(J.determinant() > 0.0) || x.squaredNorm() >= limit2) return false;
  xy = x;
  return true;
}

namespace {
/// The eight coefficients as plain numbers, for the vectorised block below.
struct Coefficients {
  double k1, k2, p1, p2, k3, k4, k5, k6;
};

/// One Newton step from (u, v), leaving the residual (ex, ey) and the Jacobian's determinant at (u, v).
inline __attribute__((always_inline)) void newtonStep(const Coefficients& k, double xd, double yd, double& u, double& v,
                                                      double& ex, double& ey, double& det) {
  const double r2 = u * u + v * v, r4 = r2 * r2, r6 = r4 * r2;
  const double num = 1.0 + k.k1 * r2 + k.k2 * r4 + k.k3 * r6, den = 1.0 + k.k4 * r2 + k.k5 * r4 + k.k6 * r6;
  const double iden = 1.0 / den, g = num * iden;  // den = 1 exactly without k4-k6
  const double dg = ((k.k1 + 2.0 * k.k2 * r2 + 3.0 * k.k3 * r4) - g * (k.k4 + 2.0 * k.k5 * r2 + 3.0 * k.k6 * r4)) * iden;
  ex = u * g + 2.0 * k.p1 * u * v + k.p2 * (r2 + 2.0 * u * u) - xd;
  ey = v * g + k.p1 * (r2 + 2.0 * v * v) + 2.0 * k.p2 * u * v - yd;
  const double cross = 2.0 * u * v * dg + 2.0 * k.p1 * u + 2.0 * k.p2 * v;
  const double j00 = g + 2.0 * u * u * dg + 2.0 * k.p1 * v + 6.0 * k.p2 * u, j11 = g + 2.0 * v * v * dg + 6.0 * k.p1 * v + 2.0 * k.p2 * u;
  det = j00 * j11 - cross * cross;
  const double inv = 1.0 / det;
  u -= (j11 * ex - cross * ey) * inv;
  v -= (j00 * ey - cross * ex) * inv;
}

/// undistortMany's fast part on one block of at most 64 points: the fitted start, two Newton steps,
/// the residual; good[i] = 1 where the point converged inside the fold. A free function (cloned for
/// x86-64-v4, x86-64-v3 and a baseline, as the batch kernels are) so that the loop vectorises.
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void newtonBlock(
    const Coefficients& k, const double a1, const double a2, const double a3, const double a4, double limit2, double tol2,
    const double* __restrict xb, const double* __restrict yb, double* __restrict xo, double* __restrict yo, double* __restrict good,
    std::size_t m) {
  for (std::size_t i = 0; i < m; ++i) {
    const double xd = xb[i], yd = yb[i], rd2 = xd * xd + yd * yd;
    const double s0 = 1.0 + rd2 * (a1 + rd2 * (a2 + rd2 * (a3 + rd2 * a4)));
    // The tangential terms, evaluated at xd, taken off first (to first order).
    const double tx = 2.0 * k.p1 * xd * yd + k.p2 * (rd2 + 2.0 * xd * xd), ty = k.p1 * (rd2 + 2.0 * yd * yd) + 2.0 * k.p2 * xd * yd;
    double u = (xd - tx) * s0, v = (yd - ty) * s0, ex = 0.0, ey = 0.0, det = 1.0;
    // Two steps, written out: a loop here would keep gcc from vectorising the outer one.
    newtonStep(k, xd, yd, u, v, ex, ey, det);
    newtonStep(k, xd, yd, u, v, ex, ey, det);
    double u2 = u, v2 = v;
    newtonStep(k, xd, yd, u2, v2, ex, ey, det);  // the residual and Jacobian at the second iterate
    xo[i] = u;
    yo[i] = v;
    // Kept as a double: a byte store beside the doubles keeps gcc from vectorising the loop.
    good[i] = (ex * ex + ey * ey <= tol2 && det > 0.0 && u * u + v * v < limit2) ? 1.0 : 0.0;
  }
}
}  // namespace

void LensDistortion::undistortMany(const double* xd_in, const double* yd_in, double* x, double* y, std::uint8_t* ok, std::size_t n,
                                   double tolerance) const noexcept {
  const double limit2 = fold_radius_ < 1e150 ? fold_radius_ * fold_radius_ : 1e300;
  constexpr std::size_t kBlock = 64;
  double good[kBlock];
  for (std::size_t b = 0; b < n; b += kBlock) {
    const std::size_t m = std::min(kBlock, n - b);
    newtonBlock({c_[0], c_[1], c_[2], c_[3], c_[4], c_[5], c_[6], c_[7]}, inverse_[0], inverse_[1], inverse_[2], inverse_[3],
                limit2, tolerance * tolerance, xd_in + b, yd_in + b, x + b, y + b, good, m);
    for (std::size_t i = 0; i < m; ++i) ok[b + i] = good[i] != 0.0 ? 1 : 0;
  }
  // What two steps leave unconverged (far out, or past the fold) the careful inverse decides.
  for (std::size_t i = 0; i < n; ++i) {
    if (ok[i]) continue;
    Eigen::Vector2d xy;
    ok[i] = undistort({xd_in[i], yd_in[i]}, xy, tolerance) ? 1 : 0;
    x[i] = ok[i] ? xy.x() : NAN;
    y[i] = ok[i] ? xy.y() : NAN;
  }
}

}  // namespace asv
