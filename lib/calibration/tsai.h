// SPDX-License-Identifier: GPL-2.0-or-later
// Tsai-style camera-to-target calibration from one view of a coplanar target (docs/math.md §2, eq 3-9):
// cMo, fx (fy = mu fx) and the paper's radial k, with the principal point and mu known.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "camera/camera_model.h"
#include "geometry/pose.h"

namespace asv {

struct TsaiOptions {
  double u0 = 0.0, v0 = 0.0;  ///< principal point (px, ViSP convention), known in advance
  double mu = 1.0;            ///< fy / fx, known in advance
  bool refine = false;        ///< Levenberg-Marquardt on the reprojection error of cMo, fx, k
};

struct TsaiResult {
  Pose cMo;
  double fx = 0.0, fy = 0.0, k = 0.0;
  CameraModel camera;            ///< fx, mu, u0, v0, k
  double rms_px = 0.0;           ///< reprojection RMS (distorted pixels) of the returned parameters
  double rms_px_linear = 0.0;    ///< the same for the closed form, before any refinement
  double condition_eq7 = 0.0;    ///< condition number of the column-scaled eq 7 system
  double condition_eq9 = 0.0;    ///< ... and of eq 9
  bool origin_shifted = false;   ///< t_y was ~0: solved with the target origin moved (see tsai.cpp)
  int refinement_iterations = 0;
};

/// `target_xy` are target points (x_w, y_w) in metres on z_w = 0, `pixels` their distorted pixels.
/// Throws asv::InputError for mismatched sizes or non-finite values, asv::DegenerateError for fewer
/// than 5 points, collinear points, or a target (nearly) parallel to the image plane.
TsaiResult calibrateTsai(const std::vector<Eigen::Vector2d>& target_xy, const std::vector<Eigen::Vector2d>& pixels,
                         const TsaiOptions& options);

}  // namespace asv
