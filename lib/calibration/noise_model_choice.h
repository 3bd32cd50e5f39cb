// SPDX-License-Identifier: GPL-2.0-or-later
// HandEyeNoiseModel::Auto (docs/calibration.md section 4): the four noise models cross-validated,
// the lever-arm one kept unless another predicts significantly more held-out views better. Used by
// calibrateHandEye; not a public entry point.
#pragma once

#include <vector>

#include "calibration/hand_eye.h"

namespace asv::detail {

/// Fills out.noise_model_used, noise_model_reason and model_scores for the views (rMe, cMo).
void chooseNoiseModel(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup, const HandEyeOptions& options,
                      HandEyeResult& out);

}  // namespace asv::detail
