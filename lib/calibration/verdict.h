// SPDX-License-Identifier: GPL-2.0-or-later
// What a person can act on after a hand-eye solve (docs/calibration.md): is the result good, which
// view is the worst, and whether (and how) to take more views.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "calibration/cross_validation.h"
#include "calibration/hand_eye.h"

namespace asv {

struct HandEyeVerdictOptions {
  /// 1 sigma above which the result is called imprecise (per axis of X).
  double rotation_sigma_deg = 0.1, translation_sigma_mm = 1.0;
};

struct HandEyeVerdict {
  bool precise = false;     ///< every 1 sigma of X below the options' limits, no warning
  bool add_views = false;   ///< imprecise, or an outlier was found
  /// X's least determined direction, in X's parent frame ({E} eye-in-hand, {R} eye-to-hand), and
  /// two rotation axes across it (same frame) that the next views should rotate the hand about.
  Eigen::Vector3d weakest = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> excite;
  std::vector<std::string> lines;  ///< the verdict as sentences, most important first
};

/// Needs r.uncertainty (the refined method with noise levels); `cv` may be null (not run);
/// `indices` are the views' file indices for the messages (empty: their positions).
/// Throws asv::InputError for a result without uncertainty.
HandEyeVerdict handEyeVerdict(const HandEyeResult& r, HandEyeSetup setup, std::size_t views, const CrossValidation* cv,
                              const std::vector<int>& indices, const HandEyeVerdictOptions& options = {});

}  // namespace asv
