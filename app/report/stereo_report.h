// SPDX-License-Identifier: GPL-2.0-or-later
// The report of `asv stereo-calibrate --report DIR`: report.md with the calibration beside OpenCV's,
// each camera's reprojection residuals as a vector field over the image, per-pair RMS bars, and the
// worst held-out pair's reconstructed board against its ideal grid; the CSV behind every plot.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "calibration/stereo_calibration.h"

namespace asv::app::report {

/// Writes DIR/report.md, residuals1.csv, residuals2.csv, pairs.csv, worst_board.csv and the PNGs
/// (gnuplot; a missing plot is noted in report.md). `views` are the pairs as calibrated
/// (viewsAsUsed), `folds` each pair held out; `summary` is the command's JSON (figures quoted).
void writeStereoReport(const std::string& dir, const StereoCalibration& c, const std::vector<StereoView>& views,
                       const std::vector<HeldOutPair>& folds, const nlohmann::json& summary);

}  // namespace asv::app::report
