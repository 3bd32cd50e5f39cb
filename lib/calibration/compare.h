// SPDX-License-Identifier: GPL-2.0-or-later
// One data set through every hand-eye solver — asv's methods, ViSP and OpenCV — with the same
// figures for each: X, error against the truth when known, ViSP's rMo residual, time per solve.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "calibration/hand_eye.h"

namespace asv {

struct MethodRun {
  std::string name;
  bool ok = false;
  std::string note;                        ///< why not ok
  Pose X;                                  ///< eMc (rMc for eye-to-hand)
  double residual_rotation_deg = 0.0, residual_translation_mm = 0.0;
  std::optional<double> error_rotation_deg, error_translation_mm;  ///< against the truth
  double time_us = 0.0;                    ///< median over the repeats
};

/// Runs asv paper / robust / refined and every peer `repeat` times each (>= 1).
std::vector<MethodRun> compareHandEye(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup,
                                      int repeat, const std::optional<Pose>& truth = std::nullopt);

}  // namespace asv
