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
/// The distorted radius r g(r^2) of the undistorted radius `ru`.
double distortedRadius(const std::array<double, 8>& c, double ru) { return ru * radial(c, ru * ru).g; }

/// Least squares of r_u / r_d - 1 on r_d^2 .. r_d^(2 kInverseTerms) over 200 undistorted radii up to `top`: the
/// start of undistortMany, not its answer, so its error only costs speed (a point it starts too far
/// from goes to the careful inverse).
LensDistortion::InverseFit fitRadialInverse(const std::array<double, 8>& c, double top) {
  constexpr int kTerms = LensDistortion::kInverseTerms;
  Eigen::Matrix<double, 200, kTerms> A;
  Eigen::Matrix<double, 200, 1> b;
  for (int i = 0; i < 200; ++i) {
    const double ru = top * (i + 1) / 200.0, rd = distortedRadius(c, ru), rd2 = rd * rd;
    double p = rd2;
    for (int j = 0; j < kTerms; ++j, p *= rd2) A(i, j) = p;
    b[i] = ru / rd - 1.0;
  }
  const Eigen::Matrix<double, kTerms, 1> a = A.colPivHouseholderQr().solve(b);
  LensDistortion::InverseFit out{};
  for (int j = 0; j < kTerms; ++j) out[static_cast<std::size_t>(j)] = a[j];
  return out;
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
    // Without an image to fit to: radii up to 1.2 (50 deg off axis), or the fold if nearer.
    inverse_ = fitRadialInverse(c_, std::min(1.2, 0.999 * fold_radius_));
  }
}

void LensDistortion::fitInverseWithin(double distorted_radius) {
  if (model_ == DistortionModel::None) return;
  if (!(distorted_radius > 0.0) || !std::isfinite(distorted_radius)) {
    throw InputError("lens distortion: the inverse's fit radius must be finite and > 0, got " + std::to_string(distorted_radius));
  }
  // The undistorted radius that images at `distorted_radius` (bisection on the one-to-one range).
  double lo = 0.0, hi = std::min(kScanLimit, 0.999 * fold_radius_);
  if (distortedRadius(c_, hi) > distorted_radius) {
    while (hi - lo > 1e-9 * hi) {
      const double mid = 0.5 * (lo + hi);
      (distortedRadius(c_, mid) < distorted_radius ? lo : hi) = mid;
    }
  }
  inverse_ = fitRadialInverse(c_, hi);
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
/// The eight coefficients as plain numbers, for the vectorised block below; T = float for the
/// first step (twice the lanes), double after it.
template <typename T>
struct Coefficients {
  T k1, k2, p1, p2, k3, k4, k5, k6;
};

/// The Jacobian of one Newton step: its entries and its determinant's inverse.
template <typename T>
struct StepJacobian {
  T j00, j11, cross, inv;
};

/// The distortion of (u, v) less (xd, yd), with the radial factor g and, when wanted, its derivative.
/// Without k4-k6 the denominator is 1 and its division is left out (Rational = false): divisions
/// bound these loops.
template <bool Rational, typename T>
inline __attribute__((always_inline)) void residual(const Coefficients<T>& k, T xd, T yd, T u, T v, T& ex, T& ey, T* g_out, T* dg_out) {
  const T r2 = u * u + v * v, r4 = r2 * r2, r6 = r4 * r2;
  const T num = T(1) + k.k1 * r2 + k.k2 * r4 + k.k3 * r6;
  const T iden = Rational ? T(1) / (T(1) + k.k4 * r2 + k.k5 * r4 + k.k6 * r6) : T(1), g = num * iden;
  ex = u * g + T(2) * k.p1 * u * v + k.p2 * (r2 + T(2) * u * u) - xd;
  ey = v * g + k.p1 * (r2 + T(2) * v * v) + T(2) * k.p2 * u * v - yd;
  if (g_out) {
    const T dnum = k.k1 + T(2) * k.k2 * r2 + T(3) * k.k3 * r4;
    *g_out = g;
    *dg_out = Rational ? (dnum - g * (k.k4 + T(2) * k.k5 * r2 + T(3) * k.k6 * r4)) * iden : dnum;
  }
}

/// One Newton step from (u, v); J keeps the Jacobian at (u, v) and its determinant's inverse.
template <bool Rational, typename T>
inline __attribute__((always_inline)) void newtonStep(const Coefficients<T>& k, T xd, T yd, T& u, T& v, StepJacobian<T>& J) {
  T ex = 0, ey = 0, g = 1, dg = 0;
  residual<Rational, T>(k, xd, yd, u, v, ex, ey, &g, &dg);
  J.cross = T(2) * u * v * dg + T(2) * k.p1 * u + T(2) * k.p2 * v;
  J.j00 = g + T(2) * u * u * dg + T(2) * k.p1 * v + T(6) * k.p2 * u;
  J.j11 = g + T(2) * v * v * dg + T(6) * k.p1 * v + T(2) * k.p2 * u;
  J.inv = T(1) / (J.j00 * J.j11 - J.cross * J.cross);
  u -= (J.j11 * ex - J.cross * ey) * J.inv;
  v -= (J.j00 * ey - J.cross * ex) * J.inv;
}

/// The fitted radial inverse r_u / r_d at r_d^2.
inline __attribute__((always_inline)) double radialInverse(const LensDistortion::InverseFit& a, double rd2) {
  double s = a[LensDistortion::kInverseTerms - 1];
  for (int j = LensDistortion::kInverseTerms - 2; j >= 0; --j) s = a[static_cast<std::size_t>(j)] + rd2 * s;
  return 1.0 + rd2 * s;
}

/// The fast part on one block of at most 64 points: pixels through `in` to distorted normalised
/// points, the fitted start, a Newton step in float (twice the lanes: it only has to bring the start
/// within float's 1e-7 of the root), one in double, the residual of the answer, the answer through
/// `out`; good[i] = 1 where it converged inside the fold. The determinant checked is that at the
/// double step's start, within that step of the answer.
template <bool Rational>
inline __attribute__((always_inline)) void newtonLoop(const Coefficients<double>& k, const Coefficients<float>& kf,
                                                      const LensDistortion::InverseFit& a, const PixelMap& in,
                                                      const PixelMap& out, double limit2, double tol2, const double* __restrict ub,
                                                      const double* __restrict vb, double* __restrict uo, double* __restrict vo,
                                                      double* __restrict good, std::size_t m) {
  // Everything the loop reads besides the points, in locals: gcc vectorises no load through a reference.
  const double iu0 = in.u0, iv0 = in.v0, isx = 1.0 / in.fx, isy = 1.0 / in.fy;
  const double ou0 = out.u0, ov0 = out.v0, ofx = out.fx, ofy = out.fy;
  for (std::size_t i = 0; i < m; ++i) {
    const double xd = (ub[i] - iu0) * isx, yd = (vb[i] - iv0) * isy, rd2 = xd * xd + yd * yd;
    const double s0 = radialInverse(a, rd2);
    // The tangential terms, evaluated at xd, taken off first (to first order).
    const double tx = 2.0 * k.p1 * xd * yd + k.p2 * (rd2 + 2.0 * xd * xd), ty = k.p1 * (rd2 + 2.0 * yd * yd) + 2.0 * k.p2 * xd * yd;
    float uf = static_cast<float>((xd - tx) * s0), vf = static_cast<float>((yd - ty) * s0);
    StepJacobian<float> Jf{};
    newtonStep<Rational, float>(kf, static_cast<float>(xd), static_cast<float>(yd), uf, vf, Jf);
    double u = uf, v = vf, ex = 0.0, ey = 0.0;
    StepJacobian<double> J{};
    newtonStep<Rational, double>(k, xd, yd, u, v, J);
    residual<Rational, double>(k, xd, yd, u, v, ex, ey, nullptr, nullptr);
    uo[i] = ou0 + ofx * u;
    vo[i] = ov0 + ofy * v;
    // Kept as a double: a byte store beside the doubles keeps gcc from vectorising the loop.
    good[i] = (ex * ex + ey * ey <= tol2 && J.inv > 0.0 && u * u + v * v < limit2) ? 1.0 : 0.0;
  }
}

/// The loop for each model as a free function, cloned for x86-64-v4, x86-64-v3 and a baseline (as
/// the batch kernels are), so that it vectorises.
#define ASV_NEWTON_BLOCK(name, rational)                                                                                         \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void name(                                       \
      const Coefficients<double>& k, const Coefficients<float>& kf, const LensDistortion::InverseFit& a, const PixelMap& in,     \
      const PixelMap& out, double limit2, double tol2, const double* __restrict ub, const double* __restrict vb,                 \
      double* __restrict uo, double* __restrict vo, double* __restrict good, std::size_t m) {                                    \
    newtonLoop<rational>(k, kf, a, in, out, limit2, tol2, ub, vb, uo, vo, good, m);                                              \
  }
ASV_NEWTON_BLOCK(newtonBlockPolynomial, false)
ASV_NEWTON_BLOCK(newtonBlockRational, true)
#undef ASV_NEWTON_BLOCK
}  // namespace

void LensDistortion::undistortMany(const double* u, const double* v, double* uu, double* vu, std::uint8_t* ok, std::size_t n,
                                   double tolerance, const PixelMap& in, const PixelMap& out) const noexcept {
  if (model_ == DistortionModel::None) {
    for (std::size_t i = 0; i < n; ++i) {
      uu[i] = out.u0 + out.fx * (u[i] - in.u0) / in.fx;
      vu[i] = out.v0 + out.fy * (v[i] - in.v0) / in.fy;
      ok[i] = std::isfinite(uu[i]) && std::isfinite(vu[i]) ? 1 : 0;
    }
    return;
  }
  const double limit2 = fold_radius_ < 1e150 ? fold_radius_ * fold_radius_ : 1e300;
  const Coefficients<double> k{c_[0], c_[1], c_[2], c_[3], c_[4], c_[5], c_[6], c_[7]};
  const auto f = [](double c) { return static_cast<float>(c); };
  const Coefficients<float> kf{f(k.k1), f(k.k2), f(k.p1), f(k.p2), f(k.k3), f(k.k4), f(k.k5), f(k.k6)};
  const auto block = k.k4 != 0.0 || k.k5 != 0.0 || k.k6 != 0.0 ? newtonBlockRational : newtonBlockPolynomial;
  constexpr std::size_t kBlock = 64;
  double good[kBlock];
  for (std::size_t b = 0; b < n; b += kBlock) {
    const std::size_t m = std::min(kBlock, n - b);
    block(k, kf, inverse_, in, out, limit2, tolerance * tolerance, u + b, v + b, uu + b, vu + b, good, m);
    for (std::size_t i = b; i < b + m; ++i) {
      ok[i] = good[i - b] != 0.0 ? 1 : 0;
      if (ok[i]) continue;
      // What the two steps leave unconverged (far out, or past the fold) the careful inverse decides.
      Eigen::Vector2d xy;
      ok[i] = undistort({(u[i] - in.u0) / in.fx, (v[i] - in.v0) / in.fy}, xy, tolerance) ? 1 : 0;
      uu[i] = ok[i] ? out.u0 + out.fx * xy.x() : NAN;
      vu[i] = ok[i] ? out.v0 + out.fy * xy.y() : NAN;
    }
  }
}

}  // namespace asv
