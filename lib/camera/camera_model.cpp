// SPDX-License-Identifier: GPL-2.0-or-later
#include "camera/camera_model.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "geometry/error.h"

namespace asv {

namespace {
/// Newton's tolerance for a lens model's inverse: 1e-7 px in the larger focal length.
double lensTolerance(double fx, double fy) { return 1e-7 / std::max(fx, fy); }
}  // namespace

CameraModel::CameraModel(double fx, double mu, double u0, double v0, double k, int width, int height)
    : fx_(fx), mu_(mu), u0_(u0), v0_(v0), k_(k), width_(width), height_(height) {
  check();
}

CameraModel::CameraModel(double fx, double mu, double u0, double v0, const LensDistortion& lens, int width, int height)
    : fx_(fx), mu_(mu), u0_(u0), v0_(v0), width_(width), height_(height), lens_(lens) {
  check();
  if (width_ > 0 && height_ > 0 && hasLens()) {
    // The batch inverse's start fitted to the image's farthest corner, with a margin of 5%.
    double r2 = 0.0;
    for (const double u : {0.0, static_cast<double>(width_)}) {
      for (const double v : {0.0, static_cast<double>(height_)}) {
        const double x = (u - u0_) / fx_, y = (v - v0_) / fy();
        r2 = std::max(r2, x * x + y * y);
      }
    }
    if (r2 > 0.0) lens_.fitInverseWithin(1.05 * std::sqrt(r2));
  }
}

void CameraModel::check() const {
  std::ostringstream msg;
  if (!std::isfinite(fx_) || fx_ <= 0.0) msg << "fx = " << fx_ << " px (expected a finite value > 0)";
  else if (!std::isfinite(mu_) || mu_ <= 0.0) msg << "mu = fy/fx = " << mu_ << " (expected a finite value > 0)";
  else if (!std::isfinite(u0_) || !std::isfinite(v0_)) msg << "principal point (" << u0_ << ", " << v0_ << ") is not finite";
  else if (!std::isfinite(k_)) msg << "k = " << k_ << " (expected finite, in px^-2)";
  else if (width_ < 0 || height_ < 0) msg << "image size " << width_ << "x" << height_ << " (expected >= 0)";
  if (!msg.str().empty()) throw InputError("CameraModel: " + msg.str());
}

DistortionModel CameraModel::distortionModel() const {
  if (hasLens()) return lens_.model();
  return k_ != 0.0 ? DistortionModel::Paper : DistortionModel::None;
}

bool CameraModel::tryUndistortToNormalized(const Eigen::Vector2d& uv, Eigen::Vector2d& xn) const noexcept {
  if (!uv.allFinite()) return false;
  if (!hasLens()) {
    if (!inDistortionDomain(uv)) return false;
    const Eigen::Vector2d xy_u = undistortCentered({uv.x() - u0_, uv.y() - v0_});
    xn = {xy_u.x() / fx_, xy_u.y() / fy()};
    return true;
  }
  double x = 0, y = 0;
  std::uint8_t ok = 0;
  undistortToNormalizedMany(&uv.x(), &uv.y(), 1, 1, &x, &y, &ok);
  if (ok) xn = {x, y};
  return ok != 0;
}

void CameraModel::undistortToNormalizedMany(const double* u, const double* v, std::size_t stride, std::size_t n, double* x, double* y,
                                            std::uint8_t* ok) const noexcept {
  undistortMany(u, v, stride, n, x, y, ok, PixelMap{});
}

void CameraModel::undistortPixelsMany(const double* u, const double* v, std::size_t stride, std::size_t n, double* uu, double* vu,
                                      std::uint8_t* ok) const noexcept {
  undistortMany(u, v, stride, n, uu, vu, ok, PixelMap{u0_, v0_, fx_, fy()});
}

void CameraModel::undistortMany(const double* u, const double* v, std::size_t stride, std::size_t n, double* a, double* b, std::uint8_t* ok,
                                const PixelMap& out) const noexcept {
  if (hasLens()) {
    lensMany(u, v, stride, n, a, b, ok, out);
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector2d xn(NAN, NAN);
    ok[i] = tryUndistortToNormalized({u[i * stride], v[i * stride]}, xn) ? 1 : 0;
    a[i] = out.u0 + out.fx * xn.x();
    b[i] = out.v0 + out.fy * xn.y();
  }
}

void CameraModel::lensMany(const double* u, const double* v, std::size_t stride, std::size_t n, double* a, double* b, std::uint8_t* ok,
                           const PixelMap& out) const noexcept {
  const PixelMap in{u0_, v0_, fx_, fy()};
  if (stride == 1) {
    lens_.undistortMany(u, v, a, b, ok, n, lensTolerance(fx_, fy()), in, out);
    return;
  }
  constexpr std::size_t kBlock = 64;
  double ub[kBlock], vb[kBlock];  // written before they are read
  for (std::size_t s = 0; s < n; s += kBlock) {
    const std::size_t m = std::min(kBlock, n - s);
    for (std::size_t i = 0; i < m; ++i) {
      ub[i] = u[(s + i) * stride];
      vb[i] = v[(s + i) * stride];
    }
    lens_.undistortMany(ub, vb, a + s, b + s, ok + s, m, lensTolerance(fx_, fy()), in, out);
  }
}

Eigen::Vector2d CameraModel::undistortCentered(const Eigen::Vector2d& xy_i) const {
  if (hasLens()) {
    Eigen::Vector2d xn;
    if (!tryUndistortToNormalized({u0_ + xy_i.x(), v0_ + xy_i.y()}, xn)) return {NAN, NAN};
    return {xn.x() * fx_, xn.y() * fy()};
  }
  const double rho2 = mu_ * mu_ * xy_i.x() * xy_i.x() + xy_i.y() * xy_i.y();
  return xy_i / (1.0 - k_ * rho2);  // eq 4-5
}

Eigen::Vector2d CameraModel::distortCentered(const Eigen::Vector2d& xy_u) const {
  if (hasLens()) {
    const Eigen::Vector2d xn(xy_u.x() / fx_, xy_u.y() / fy());
    if (!(xn.norm() < lens_.foldRadius())) {
      std::ostringstream msg;
      msg << "CameraModel: undistorted point (" << xy_u.x() << ", " << xy_u.y() << ") px lies past the lens model's fold radius " << lens_.foldRadius();
      throw DegenerateError(msg.str());
    }
    const Eigen::Vector2d xd = lens_.distort(xn);
    return {xd.x() * fx_, xd.y() * fy()};
  }
  const double rho2 = mu_ * mu_ * xy_u.x() * xy_u.x() + xy_u.y() * xy_u.y();
  const double disc = 1.0 + 4.0 * k_ * rho2;
  if (disc < 0.0) {
    std::ostringstream msg;
    msg << "CameraModel: undistorted point (" << xy_u.x() << ", " << xy_u.y() << ") px lies outside the distortion model (1 + 4 k rho^2 = " << disc << " < 0)";
    throw DegenerateError(msg.str());
  }
  return (2.0 / (1.0 + std::sqrt(disc))) * xy_u;  // stable root of k rho^2 s^2 + s - 1 = 0
}

bool CameraModel::project(const Eigen::Vector3d& P_c, Eigen::Vector2d& uv) const noexcept {
  if (!(P_c.z() > 0.0) || !P_c.allFinite()) return false;
  if (hasLens()) {
    const Eigen::Vector2d xn(P_c.x() / P_c.z(), P_c.y() / P_c.z());
    if (!(xn.norm() < lens_.foldRadius())) return false;
    const Eigen::Vector2d xd = lens_.distort(xn);
    uv = {u0_ + fx_ * xd.x(), v0_ + fy() * xd.y()};
    return true;
  }
  const double xu = fx_ * P_c.x() / P_c.z();
  const double yu = fy() * P_c.y() / P_c.z();
  const double disc = 1.0 + 4.0 * k_ * (mu_ * mu_ * xu * xu + yu * yu);
  if (disc < 0.0) return false;
  const double s = 2.0 / (1.0 + std::sqrt(disc));
  uv = {u0_ + s * xu, v0_ + s * yu};
  return true;
}

Eigen::Vector2d CameraModel::project(const Eigen::Vector3d& P_c) const {
  Eigen::Vector2d uv;
  if (!project(P_c, uv)) {
    std::ostringstream msg;
    msg << "CameraModel::project: point (" << P_c.transpose() << ") m is behind the camera or outside the distortion model";
    throw DegenerateError(msg.str());
  }
  return uv;
}

Eigen::Vector2d CameraModel::undistortToNormalized(const Eigen::Vector2d& uv) const {
  if (hasLens()) {
    Eigen::Vector2d xn;
    if (!tryUndistortToNormalized(uv, xn)) {
      std::ostringstream msg;
      msg << "CameraModel: pixel (" << uv.x() << ", " << uv.y() << ") lies where the " << toString(lens_.model())
          << " lens model cannot be inverted (past its fold radius " << lens_.foldRadius() << ")";
      throw DegenerateError(msg.str());
    }
    return xn;
  }
  const Eigen::Vector2d xy_u = undistortCentered({uv.x() - u0_, uv.y() - v0_});
  return {xy_u.x() / fx_, xy_u.y() / fy()};
}

bool CameraModel::inDistortionDomain(const Eigen::Vector2d& uv) const {
  if (hasLens()) {
    Eigen::Vector2d xn;
    return tryUndistortToNormalized(uv, xn);
  }
  const double x = uv.x() - u0_, y = uv.y() - v0_;
  return std::abs(k_) * (mu_ * mu_ * x * x + y * y) < 1.0;
}

vpCameraParameters CameraModel::toVisp() const {
  if (hasLens()) {
    throw InputError(std::string("CameraModel::toVisp: ViSP 3.5's camera model has no ") + toString(lens_.model()) +
                     " distortion; this path needs a camera with the paper's k or none");
  }
  if (k_ == 0.0) return vpCameraParameters(fx_, fy(), u0_, v0_);
  const double fy2 = fy() * fy();
  return vpCameraParameters(fx_, fy(), u0_, v0_, -k_ * fy2, k_ * fy2);
}

CameraModel CameraModel::fromVisp(const vpCameraParameters& cam, int width, int height) {
  const double px = cam.get_px(), py = cam.get_py();
  double k = 0.0;
  if (cam.get_projModel() == vpCameraParameters::perspectiveProjWithDistortion) k = cam.get_kdu() / (py * py);
  else if (cam.get_projModel() != vpCameraParameters::perspectiveProjWithoutDistortion)
    throw InputError("CameraModel::fromVisp: only ViSP's perspective models (with or without kud/kdu) are supported");
  if (!(px > 0.0)) throw InputError("CameraModel::fromVisp: px must be > 0");
  return CameraModel(px, py / px, cam.get_u0(), cam.get_v0(), k, width, height);
}

}  // namespace asv
