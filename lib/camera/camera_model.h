// SPDX-License-Identifier: GPL-2.0-or-later
// Pinhole camera with the paper's one-parameter radial distortion (docs/math.md §2, eq 4-5).
//
// Pixels follow ViSP's convention: (u, v) with the centre of the top-left pixel at (0, 0).
// The paper's image coordinates are pixels measured from the principal point:
//   x_i = u - u0, y_i = v - v0  (distorted),
// and eq 4-5 undistort them in closed form:
//   x_u = x_i / (1 - k rho_i^2),  y_u = y_i / (1 - k rho_i^2),  rho_i^2 = mu^2 x_i^2 + y_i^2,
// with x_u = fx x_c / z_c, y_u = fy y_c / z_c, mu = fy / fx, k in px^-2. The forward model is the
// root of a quadratic: s = 2 / (1 + sqrt(1 + 4 k rho_u^2)), (x_i, y_i) = s (x_u, y_u).
//
// Relation to ViSP's perspectiveProjWithDistortion (u = u0 + px x (1 + kud r^2) with r^2 in
// normalised coordinates, and x = (u - u0)(1 + kdu r_d^2)/px): since rho^2 = fy^2 r^2, to first
// order kdu = k fy^2 and kud = -k fy^2. The two models agree only to first order in k rho^2 (the
// paper's has all higher orders of 1/(1 - k rho^2), ViSP's none); fx != fy in ViSP's r^2 is not
// weighted as mu^2 x^2 is here. toVisp() uses the first-order values; undistortion error of that
// approximation is k^2 rho^4 relative, e.g. 4e-4 px at rho = 1000 px for k = 2e-8.
//
// A camera carries either the paper's k or a lens model (Brown-Conrady or rational, OpenCV's,
// lens_distortion.h), never both. With a lens model, "undistorted centred pixels" are
// (fx x, fy y) of the undistorted normalised ray, so everything written on them (the stereo
// kernels, the renderer's rays) is the same code with k = 0. The inverse is iterative (Newton, to
// 1e-7 px) and fails, with a status, past the lens's fold radius.
#pragma once

#include <Eigen/Core>
#include <visp3/core/vpCameraParameters.h>

#include "camera/lens_distortion.h"

namespace asv {

class CameraModel {
 public:
  CameraModel() = default;
  /// Throws asv::InputError if fx <= 0, mu <= 0, anything is not finite, or width/height < 0.
  CameraModel(double fx, double mu, double u0, double v0, double k = 0.0, int width = 0, int height = 0);
  /// With a lens model (Brown-Conrady or rational) instead of k; the same checks.
  CameraModel(double fx, double mu, double u0, double v0, const LensDistortion& lens, int width = 0, int height = 0);

  double fx() const { return fx_; }
  double fy() const { return mu_ * fx_; }
  double mu() const { return mu_; }
  double u0() const { return u0_; }
  double v0() const { return v0_; }
  double k() const { return k_; }
  int width() const { return width_; }    ///< 0 when unknown
  int height() const { return height_; }  ///< 0 when unknown
  const LensDistortion& lens() const { return lens_; }
  /// None, Paper (k != 0), BrownConrady or Rational.
  DistortionModel distortionModel() const;
  bool hasLens() const { return !lens_.isIdentity(); }

  /// Camera-frame point -> distorted pixel (u, v). Returns false (pixel untouched) if z <= 0 or the
  /// point lies outside the distortion model's domain (1 + 4 k rho_u^2 < 0). Never throws.
  bool project(const Eigen::Vector3d& P_c, Eigen::Vector2d& uv) const noexcept;
  /// As above; throws asv::DegenerateError instead of returning false.
  Eigen::Vector2d project(const Eigen::Vector3d& P_c) const;

  /// Paper coordinates: distorted (x_i, y_i) -> undistorted (x_u, y_u) (eq 4-5), both from the
  /// principal point in px. With a lens model: NaN where the inverse fails (see tryUndistort...).
  Eigen::Vector2d undistortCentered(const Eigen::Vector2d& xy_i) const;
  /// Undistorted (x_u, y_u) -> distorted (x_i, y_i); requires 1 + 4 k rho_u^2 >= 0 (a lens model:
  /// inside its fold radius). Throws asv::DegenerateError otherwise.
  Eigen::Vector2d distortCentered(const Eigen::Vector2d& xy_u) const;
  /// Distorted pixel (u, v) -> normalised ray (x_c / z_c, y_c / z_c). Throws asv::DegenerateError
  /// naming the pixel where a lens model's inverse does not converge.
  Eigen::Vector2d undistortToNormalized(const Eigen::Vector2d& uv) const;
  /// The same, false (xn untouched) instead of throwing, or for a pixel that is not finite.
  bool tryUndistortToNormalized(const Eigen::Vector2d& uv, Eigen::Vector2d& xn) const noexcept;
  /// n pixels (u[i * stride], v[i * stride]) -> normalised rays (x[i], y[i]), ok[i] = 0 (rays NaN)
  /// where tryUndistortToNormalized would fail. A lens model's pixels go through
  /// LensDistortion::undistortMany (the one inverse every lens path uses); others one at a time.
  void undistortToNormalizedMany(const double* u, const double* v, std::size_t stride, std::size_t n, double* x, double* y,
                                 std::uint8_t* ok) const noexcept;
  /// The same as pixels of the undistorted pinhole: (u0 + fx x, v0 + fy y), in one pass.
  void undistortPixelsMany(const double* u, const double* v, std::size_t stride, std::size_t n, double* uu, double* vu,
                           std::uint8_t* ok) const noexcept;
  /// Whether (u, v) lies where undistortion is one-to-one (|k| rho_i^2 < 1; a lens model: its
  /// inverse converges inside the fold radius).
  bool inDistortionDomain(const Eigen::Vector2d& uv) const;

  /// ViSP parameters (px = fx, py = fy); with k != 0 the first-order kud/kdu above. Throws
  /// asv::InputError for a lens model, which ViSP 3.5's camera model cannot hold.
  vpCameraParameters toVisp() const;
  /// From ViSP; k = kdu / py^2 when ViSP's model has distortion (see the header comment).
  static CameraModel fromVisp(const vpCameraParameters& cam, int width = 0, int height = 0);

 private:
  void check() const;
  /// Either of the two above: rays through `out` (the identity: normalised).
  void undistortMany(const double* u, const double* v, std::size_t stride, std::size_t n, double* a, double* b, std::uint8_t* ok,
                     const PixelMap& out) const noexcept;
  /// A lens model's pixels through undistortMany, gathered a block at a time when strided.
  void lensMany(const double* u, const double* v, std::size_t stride, std::size_t n, double* a, double* b, std::uint8_t* ok,
                const PixelMap& out) const noexcept;
  double fx_ = 1.0, mu_ = 1.0, u0_ = 0.0, v0_ = 0.0, k_ = 0.0;
  int width_ = 0, height_ = 0;
  LensDistortion lens_;
};

}  // namespace asv
