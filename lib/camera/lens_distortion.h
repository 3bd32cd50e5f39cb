// SPDX-License-Identifier: GPL-2.0-or-later
// The Brown-Conrady lens model OpenCV uses (radial k1-k3, tangential p1, p2) and its rational
// extension (k4-k6 in the denominator), on normalised coordinates x = X / Z, y = Y / Z:
//   r^2 = x^2 + y^2,  g = (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6)
//   x_d = x g + 2 p1 x y + p2 (r^2 + 2 x^2),  y_d = y g + p1 (r^2 + 2 y^2) + 2 p2 x y
// (docs/math.md §2b). Coefficients are kept in OpenCV's order (k1, k2, p1, p2, k3, k4, k5, k6).
//
// The forward map is one-to-one only up to the radius where the radial map r g(r^2) stops
// increasing (e.g. k1 = -0.36 alone folds at r = 0.96). That radius is found once, when the model is
// made (`foldRadius()`); the inverse (Newton's method on the 2-D map) is accepted only when it
// converges inside it with a positive Jacobian, and reports failure otherwise instead of returning
// a point on the wrong branch.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>

namespace asv {

enum class DistortionModel : std::uint8_t {
  None,          ///< pinhole
  Paper,         ///< the paper's one-parameter radial model k (px^-2), CameraModel::k()
  BrownConrady,  ///< k1, k2, p1, p2, k3
  Rational,      ///< k1, k2, p1, p2, k3, k4, k5, k6
};

/// "none" | "paper" | "brown_conrady" | "rational".
const char* toString(DistortionModel m);
/// Throws asv::InputError naming `where` and the value otherwise.
DistortionModel parseDistortionModel(const std::string& name, const std::string& where);

/// The forward map on all eight coefficients (zero where a model has none), with its Jacobian
/// d(x_d, y_d)/d(x, y) when `J` is given: what LensDistortion::distort() computes, for solvers that
/// vary the coefficients.
Eigen::Vector2d distortNormalized(const std::array<double, 8>& c, const Eigen::Vector2d& xy, Eigen::Matrix2d* J = nullptr);

/// Pixels of normalised points: (u0 + fx x, v0 + fy y); the identity by default.
struct PixelMap {
  double u0 = 0.0, v0 = 0.0, fx = 1.0, fy = 1.0;
};

class LensDistortion {
 public:
  /// The fitted radial inverse's terms: r_u / r_d - 1 in r_d^2 .. r_d^(2 kInverseTerms).
  static constexpr int kInverseTerms = 6;
  using InverseFit = std::array<double, kInverseTerms>;

  /// No distortion.
  LensDistortion() = default;
  /// `coefficients` in OpenCV's order; 4 (k1 k2 p1 p2, as Kalibr's radtan), 5 (brown_conrady) or
  /// 8 (rational; 5 or 8 with `model` Rational). Throws asv::InputError for another count or a
  /// coefficient that is not finite. A rational denominator's first root bounds the fold radius.
  LensDistortion(DistortionModel model, const Eigen::VectorXd& coefficients);

  DistortionModel model() const { return model_; }
  bool isIdentity() const { return model_ == DistortionModel::None; }
  /// The coefficients this model carries, OpenCV's order (5 for BrownConrady, 8 for Rational).
  Eigen::VectorXd coefficients() const;
  /// All eight, zero where the model has none.
  const std::array<double, 8>& all() const { return c_; }
  /// Undistorted radius (normalised) beyond which the forward map folds back; +inf if it never does.
  double foldRadius() const { return fold_radius_; }

  /// Fits undistortMany's start to distorted radii up to `distorted_radius` (normalised), the
  /// image's corners for a camera, where it is needed.
  /// Only speed depends on it. Throws asv::InputError unless the radius is finite and > 0.
  void fitInverseWithin(double distorted_radius);

  /// Undistorted normalised (x, y) -> distorted normalised; the 2x2 Jacobian when `J` is given.
  Eigen::Vector2d distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* J = nullptr) const;
  /// Distorted normalised -> undistorted normalised by Newton's method until |distort(x) - xd| <=
  /// `tolerance` (normalised units). False (xy untouched) when the inverse does not converge inside
  /// the fold radius with a positive Jacobian determinant.
  bool undistort(const Eigen::Vector2d& xd, Eigen::Vector2d& xy, double tolerance) const noexcept;
  /// The same for n points, pixels to pixels: (u, v) maps through `in` to distorted normalised
  /// points, the undistorted ones through `out` to (uu, vu) (both identities by default: normalised
  /// in and out); ok[i] = 0 where the inverse fails, uu and vu then NaN. From a fitted radial
  /// inverse, two Newton steps without branches on the data (so the loop vectorises), the residual
  /// checked against `tolerance` (normalised), and the careful undistort() above for any point they
  /// leave unconverged: the same answer, to the tolerance.
  void undistortMany(const double* u, const double* v, double* uu, double* vu, std::uint8_t* ok, std::size_t n, double tolerance,
                     const PixelMap& in = {}, const PixelMap& out = {}) const noexcept;

 private:
  DistortionModel model_ = DistortionModel::None;
  std::array<double, 8> c_{};  ///< k1, k2, p1, p2, k3, k4, k5, k6
  double fold_radius_ = 1e300;
  /// undistortMany's start, r_u / r_d ~ 1 + a1 r_d^2 + ... + a6 r_d^12, fitted over the image
  /// (fitInverseWithin) or to undistorted radii of 1.2 (50 deg off axis), the fold if nearer.
  InverseFit inverse_{};
};

}  // namespace asv
