// SPDX-License-Identifier: GPL-2.0-or-later
// Absolute orientation by unit quaternions (Horn 1987): the rigid bMa minimising
// sum |b_i - (R a_i + t)|^2 over paired points.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "geometry/pose.h"

namespace asv {

struct AbsoluteOrientation {
  Pose bMa;
  double rms_m = 0.0;  ///< RMS of the residuals |b_i - bMa a_i|
};

/// Throws asv::InputError for fewer than 3 pairs, mismatched sizes or non-finite points, and
/// asv::DegenerateError for collinear (or coincident) points.
AbsoluteOrientation absoluteOrientation(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b);

}  // namespace asv
