// SPDX-License-Identifier: GPL-2.0-or-later
#include "calibration/tsai.h"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

#include "numerics/least_squares.h"
#include "geometry/error.h"
#include "geometry/units.h"

namespace asv {
namespace {

/// Least squares with each column scaled to unit norm (docs/math.md §2: column 3 of eq 9 is ~1e5 x
/// column 1; unscaled, the final reconstruction error is ~6e-8 mm instead of ~1e-11 mm).
Eigen::VectorXd scaledLeastSquares(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double& condition) {
  const Eigen::VectorXd norms = A.colwise().norm();
  for (Eigen::Index j = 0; j < norms.size(); ++j) {
    if (!(norms[j] > 0.0)) throw DegenerateError("tsai: a column of the linear system is zero (degenerate target view)");
  }
  const Eigen::MatrixXd As = A * norms.cwiseInverse().asDiagonal();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(As, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  condition = s[s.size() - 1] > 0.0 ? s[0] / s[s.size() - 1] : INFINITY;
  return svd.solve(b).cwiseQuotient(norms);
}

struct Linear {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  double fx, k, cond7, cond9;
};

/// The rotation with first rows (r11 r12 r13) and (r21 r22 r23), projected onto SO(3) (a no-op for
/// exact data; the clamping of r13, r23 can leave the rows slightly off). Throws for a target
/// parallel to the image plane.
Eigen::Matrix3d rotationFromRows(double r11, double r12, double r13, double r21, double r22, double r23) {
  const Eigen::Vector3d row1(r11, r12, r13), row2(r21, r22, r23);
  Eigen::Matrix3d R;
  R.row(0) = row1;
  R.row(1) = row2;
  R.row(2) = row1.cross(row2);
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  R = svd.matrixU() * svd.matrixV().transpose();
  const double tilt = std::hypot(R(2, 0), R(2, 1));
  if (tilt < 1e-4) {
    std::ostringstream msg;
    msg << "tsai: the target is parallel to the image plane (tilt " << std::asin(std::min(1.0, tilt)) * kDegPerRad
        << " deg): only fx/tz is observable; tilt the target by 10 deg or more";
    throw DegenerateError(msg.str());
  }
  return R;
}

/// eq 9 (x rows as printed, plus the y rows of eq 5 in the same unknowns):
///   [-x_i, X, -X rho^2] [t_z, fx, k fx]^T = x_i (r31 x_w + r32 y_w),      X = r11 x_w + r12 y_w + t_x
///   [-y_i, mu Y, -mu Y rho^2] [...]      = y_i (r31 x_w + r32 y_w),      Y = r21 x_w + r22 y_w + t_y
Eigen::Vector3d solveEq9(const std::vector<Eigen::Vector2d>& xy, const std::vector<Eigen::Vector2d>& xi, double mu, const Eigen::Matrix3d& R,
                         double tx, double ty, double& cond) {
  const auto m = static_cast<Eigen::Index>(xy.size());
  Eigen::MatrixXd C(2 * m, 3);
  Eigen::VectorXd d(2 * m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double xw = xy[i].x(), yw = xy[i].y(), x = xi[i].x(), y = xi[i].y();
    const double X = R(0, 0) * xw + R(0, 1) * yw + tx, Y = R(1, 0) * xw + R(1, 1) * yw + ty;
    const double rho2 = mu * mu * x * x + y * y, w = R(2, 0) * xw + R(2, 1) * yw;
    C.row(2 * i) << -x, X, -X * rho2;
    d[2 * i] = x * w;
    C.row(2 * i + 1) << -y, mu * Y, -mu * Y * rho2;
    d[2 * i + 1] = y * w;
  }
  return scaledLeastSquares(C, d, cond);
}

/// The closed form of eq 7-9 with target points `xy` (origin as given) and centred pixels `xi`.
Linear solveLinear(const std::vector<Eigen::Vector2d>& xy, const std::vector<Eigen::Vector2d>& xi, double mu) {
  const auto m = static_cast<Eigen::Index>(xy.size());
  // eq 7: [x_w y_i, y_w y_i, y_i, -mu x_i x_w, -mu x_i y_w] rho = mu x_i
  Eigen::MatrixXd A(m, 5);
  Eigen::VectorXd b(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double xw = xy[i].x(), yw = xy[i].y(), x = xi[i].x(), y = xi[i].y();
    A.row(i) << xw * y, yw * y, y, -mu * x * xw, -mu * x * yw;
    b[i] = mu * x;
  }
  Linear L{};
  const Eigen::VectorXd rho = scaledLeastSquares(A, b, L.cond7);
  // eq 8 (corrected): S t_y^2 - D^2 t_y^4 = 1, smaller root in a stable form.
  const double S = rho[0] * rho[0] + rho[1] * rho[1] + rho[3] * rho[3] + rho[4] * rho[4];
  const double D = rho[0] * rho[4] - rho[1] * rho[3];
  const double disc = std::max(S * S - 4.0 * D * D, 0.0);
  double ty = std::sqrt(2.0 / (S + std::sqrt(disc)));
  // Sign of t_y from the image point farthest from the centre.
  Eigen::Index far = 0;
  for (Eigen::Index i = 1; i < m; ++i) {
    if (xi[i].squaredNorm() > xi[far].squaredNorm()) far = i;
  }
  const double xc = (rho[0] * xy[far].x() + rho[1] * xy[far].y() + rho[2]) * ty;
  const double yc = (rho[3] * xy[far].x() + rho[4] * xy[far].y() + 1.0) * ty;
  if (xc * xi[far].x() < 0.0 || yc * xi[far].y() < 0.0) ty = -ty;
  const double r11 = rho[0] * ty, r12 = rho[1] * ty, tx = rho[2] * ty, r21 = rho[3] * ty, r22 = rho[4] * ty;
  // r13^2, r23^2 from unit rows; the larger by its square root, the other from r13 r23 = -(r11 r21 + r12 r22).
  const double r13_2 = std::max(0.0, 1.0 - r11 * r11 - r12 * r12);
  const double r23_2 = std::max(0.0, 1.0 - r21 * r21 - r22 * r22);
  const double prod = -(r11 * r21 + r12 * r22);
  double r13, r23;
  if (r13_2 >= r23_2) {
    r13 = std::sqrt(r13_2);
    r23 = r13 > 0.0 ? prod / r13 : 0.0;
  } else {
    r23 = std::sqrt(r23_2);
    r13 = r23 > 0.0 ? prod / r23 : 0.0;
  }
  for (int attempt = 0; attempt < 2; ++attempt) {
    const Eigen::Matrix3d R = rotationFromRows(r11, r12, r13, r21, r22, r23);
    const Eigen::Vector3d sol = solveEq9(xy, xi, mu, R, tx, ty, L.cond9);
    if (sol[1] < 0.0 && attempt == 0) {  // fx < 0: the other sign of (r13, r23)
      r13 = -r13;
      r23 = -r23;
      continue;
    }
    L.R = R;
    L.t = {tx, ty, sol[0]};
    L.fx = sol[1];
    L.k = sol[2] / sol[1];
    return L;
  }
  throw DegenerateError("tsai: no solution with a positive focal length (is the principal point or mu wrong?)");
}

double rmsReprojection(const CameraModel& cam, const Pose& cMo, const std::vector<Eigen::Vector2d>& xy,
                       const std::vector<Eigen::Vector2d>& pixels) {
  double sum = 0.0;
  for (std::size_t i = 0; i < xy.size(); ++i) {
    Eigen::Vector2d uv;
    if (!cam.project(cMo.act({xy[i].x(), xy[i].y(), 0.0}), uv)) return INFINITY;
    sum += (uv - pixels[i]).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(xy.size()));
}

}  // namespace

namespace {
void checkTsaiInput(const std::vector<Eigen::Vector2d>& target_xy, const std::vector<Eigen::Vector2d>& pixels, const TsaiOptions& options) {
  if (target_xy.size() != pixels.size()) {
    throw InputError("tsai: " + std::to_string(target_xy.size()) + " target points but " + std::to_string(pixels.size()) +
                     " pixels");
  }
  if (!std::isfinite(options.u0) || !std::isfinite(options.v0) || !(options.mu > 0.0) || !std::isfinite(options.mu)) {
    throw InputError("tsai: principal point must be finite and mu > 0");
  }
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    if (!target_xy[i].allFinite() || !pixels[i].allFinite()) {
      throw InputError("tsai: point " + std::to_string(i) + " is not finite");
    }
  }
  if (pixels.size() < 5) {
    throw DegenerateError("tsai: eq 7 needs at least 5 points, got " + std::to_string(pixels.size()));
  }
  // Collinear target points leave eq 7 rank deficient.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : target_xy) mean += p;
  mean /= static_cast<double>(target_xy.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : target_xy) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  if (!(es.eigenvalues()[0] > 1e-12 * es.eigenvalues()[1]) || !(es.eigenvalues()[1] > 0.0)) {
    throw DegenerateError("tsai: the target points are collinear (or coincide); a planar calibration needs a 2D spread");
  }
}

/// The closed form, direct or with the target origin shifted (`shifted`). t_y ~ 0 (the {W} origin
/// in the camera's x-z plane) makes eq 7 divide by ~0. docs/math.md says to swap x and y;
/// equivalently, and without changing handedness, we also solve with the target origin moved to
/// the point imaged farthest from that plane (t = t' - R p0) and keep that solution when the direct
/// one fails or reprojects at least twice as badly.
Linear closedForm(const std::vector<Eigen::Vector2d>& target_xy, const std::vector<Eigen::Vector2d>& pixels, const TsaiOptions& options, bool& shifted) {
  std::vector<Eigen::Vector2d> xi(pixels.size());
  double max_y = -1.0;
  std::size_t max_y_index = 0;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    xi[i] = pixels[i] - Eigen::Vector2d(options.u0, options.v0);
    if (std::abs(xi[i].y()) > max_y) {
      max_y = std::abs(xi[i].y());
      max_y_index = i;
    }
  }
  const Eigen::Vector2d p0 = target_xy[max_y_index];
  std::vector<Eigen::Vector2d> moved(target_xy.size());
  for (std::size_t i = 0; i < target_xy.size(); ++i) moved[i] = target_xy[i] - p0;
  const auto rms = [&](const Linear& l) -> double {
    if (!(l.t.z() > 0.0) || !(l.fx > 0.0) || !l.R.allFinite() || !l.t.allFinite()) return INFINITY;
    try {
      return rmsReprojection(CameraModel(l.fx, options.mu, options.u0, options.v0, l.k), Pose(Quaternion::fromRotationMatrix(l.R), l.t),
                             target_xy, pixels);
    } catch (const Error&) {
      return INFINITY;
    }
  };
  Linear L{};
  double rms_direct = INFINITY;
  std::string direct_failure;
  try {
    L = solveLinear(target_xy, xi, options.mu);
    rms_direct = rms(L);
  } catch (const DegenerateError& e) {
    direct_failure = e.what();
  }
  Linear Ls{};
  double rms_shift = INFINITY;
  try {
    Ls = solveLinear(moved, xi, options.mu);
    Ls.t -= Ls.R * Eigen::Vector3d(p0.x(), p0.y(), 0.0);
    rms_shift = rms(Ls);
  } catch (const DegenerateError&) {
    if (!std::isfinite(rms_direct)) throw;
  }
  if (!std::isfinite(rms_direct) && !std::isfinite(rms_shift)) {
    throw DegenerateError(direct_failure.empty() ? "tsai: no valid closed-form solution (target behind the camera?)" : direct_failure);
  }
  shifted = rms_shift < 0.5 * rms_direct;
  return shifted ? Ls : L;
}

/// Levenberg-Marquardt on the pixels over pose, fx and k, kept when it reprojects no worse.
void refineTsai(const std::vector<Eigen::Vector2d>& target_xy, const std::vector<Eigen::Vector2d>& pixels, const TsaiOptions& options, TsaiResult& out) {
  // x = [theta-u (3), t (3), fx, k * 1e8]; k scaled to order 1 for the solver.
  Eigen::VectorXd x0(8);
  x0 << out.cMo.q.toRotationVector(), out.cMo.t, out.fx, out.k * 1e8;
  const auto f = [&](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd*) {
    r.resize(static_cast<Eigen::Index>(2 * pixels.size()));
    const Pose cMo(Quaternion::fromRotationVector(x.head<3>()), x.segment<3>(3));
    const double fx = x[6] > 1e-9 ? x[6] : 1e-9;
    const CameraModel cam(fx, options.mu, options.u0, options.v0, x[7] * 1e-8);
    for (std::size_t i = 0; i < pixels.size(); ++i) {
      Eigen::Vector2d uv;
      if (!cam.project(cMo.act({target_xy[i].x(), target_xy[i].y(), 0.0}), uv)) uv.setConstant(1e6);
      r.segment<2>(static_cast<Eigen::Index>(2 * i)) = uv - pixels[i];
    }
  };
  const LmResult lm = levenbergMarquardt(f, x0, false);
  const Pose refined(Quaternion::fromRotationVector(lm.x.head<3>()), lm.x.segment<3>(3));
  const CameraModel cam(lm.x[6], options.mu, options.u0, options.v0, lm.x[7] * 1e-8);
  if (rmsReprojection(cam, refined, target_xy, pixels) <= out.rms_px_linear) {
    out.cMo = refined;
    out.fx = lm.x[6];
    out.k = lm.x[7] * 1e-8;
    out.camera = cam;
  }
  out.refinement_iterations = lm.iterations;
}
}  // namespace

TsaiResult calibrateTsai(const std::vector<Eigen::Vector2d>& target_xy, const std::vector<Eigen::Vector2d>& pixels,
                         const TsaiOptions& options) {
  checkTsaiInput(target_xy, pixels, options);
  TsaiResult out;
  const Linear L = closedForm(target_xy, pixels, options, out.origin_shifted);
  if (!(L.t.z() > 0.0)) throw DegenerateError("tsai: the solution puts the target behind the camera");
  out.cMo = Pose(Quaternion::fromRotationMatrix(L.R), L.t);
  out.fx = L.fx;
  out.k = L.k;
  out.condition_eq7 = L.cond7;
  out.condition_eq9 = L.cond9;
  out.camera = CameraModel(L.fx, options.mu, options.u0, options.v0, L.k);
  out.rms_px_linear = rmsReprojection(out.camera, out.cMo, target_xy, pixels);
  if (options.refine) refineTsai(target_xy, pixels, options, out);
  out.fy = options.mu * out.fx;
  out.rms_px = rmsReprojection(out.camera, out.cMo, target_xy, pixels);
  return out;
}

}  // namespace asv
