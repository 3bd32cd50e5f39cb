// SPDX-License-Identifier: GPL-2.0-or-later
#include "camera/camera_model.h"

#include <cmath>
#include <sstream>

#include "geometry/error.h"

namespace asv {

CameraModel::CameraModel(double fx, double mu, double u0, double v0, double k, int width, int height)
    : fx_(fx), mu_(mu), u0_(u0), v0_(v0), k_(k), width_(width), height_(height) {
  std::ostringstream msg;
  if (!std::isfinite(fx) || fx <= 0.0) msg << "fx = " << fx << " px (expected a finite value > 0)";
  else if (!std::isfinite(mu) || mu <= 0.0) msg << "mu = fy/fx = " << mu << " (expected a finite value > 0)";
  else if (!std::isfinite(u0) || !std::isfinite(v0)) msg << "principal point (" << u0 << ", " << v0 << ") is not finite";
  else if (!std::isfinite(k)) msg << "k = " << k << " (expected finite, in px^-2)";
  else if (width < 0 || height < 0) msg << "image size " << width << "x" << height << " (expected >= 0)";
  if (!msg.str().empty()) throw InputError("CameraModel: " + msg.str());
}

Eigen::Vector2d CameraModel::undistortCentered(const Eigen::Vector2d& xy_i) const {
  const double rho2 = mu_ * mu_ * xy_i.x() * xy_i.x() + xy_i.y() * xy_i.y();
  return xy_i / (1.0 - k_ * rho2);  // eq 4-5
}

Eigen::Vector2d CameraModel::distortCentered(const Eigen::Vector2d& xy_u) const {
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
  const Eigen::Vector2d xy_u = undistortCentered({uv.x() - u0_, uv.y() - v0_});
  return {xy_u.x() / fx_, xy_u.y() / fy()};
}

bool CameraModel::inDistortionDomain(const Eigen::Vector2d& uv) const {
  const double x = uv.x() - u0_, y = uv.y() - v0_;
  return std::abs(k_) * (mu_ * mu_ * x * x + y * y) < 1.0;
}

vpCameraParameters CameraModel::toVisp() const {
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
