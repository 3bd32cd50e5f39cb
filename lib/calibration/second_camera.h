// SPDX-License-Identifier: GPL-2.0-or-later
// The second camera from a common target (docs/math.md §4, eq 18): eMc2 = eMc1 c1Mo c2Mo^-1 and
// c2Mc1 = c2Mo c1Mo^-1, from one view or averaged over all views where both cameras see the target.
#pragma once

#include <vector>

#include "calibration/hand_eye.h"

namespace asv {

struct SecondCameraResult {
  Pose c2Mc1, eMc2;
  std::vector<ViewResidual> per_view;  ///< each view's c2Mc1 against the average
  double rotation_rms_deg = 0.0, translation_rms_mm = 0.0;
};

/// c2Mc1 averaged over the views (rotation: the quaternion mean, i.e. the principal eigenvector of
/// sum q q^T; translation: arithmetic mean), then eMc2 = eMc1 c2Mc1^-1. Throws asv::InputError for
/// no views or mismatched counts.
SecondCameraResult calibrateSecondCamera(const Pose& eMc1, const std::vector<Pose>& c1Mo, const std::vector<Pose>& c2Mo);

}  // namespace asv
