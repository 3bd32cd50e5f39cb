// SPDX-License-Identifier: GPL-2.0-or-later
// The report of `asv sim`: summary.json, log.csv, limits.csv, the plots, the first and last
// frames with the detections drawn, and report.md.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "sim/simulation.h"

namespace asv::app::report {

/// {"scenario", "converged", "iterations", "sim_time_s", "final_estimated_error", "final_true_error",
///  "max_joint_velocity_deg_s", "steps_per_second", "states", "calibration", "controller", "cameras",
///  "timing", "succeeded"}, and for a moving target "tracking" (trackingJson).
nlohmann::json simSummary(const Scenario& scenario, const SimulationResult& result);
/// {"from_s", "to_s", "rms_translation_mm", "max_translation_mm", "rms_rotation_deg", "max_rotation_deg",
///  "lost_steps", "target_speed_m_s", ...}: TrackingFigures; NaN figures are null.
nlohmann::json trackingJson(const TrackingFigures& f);

/// Writes the whole report into `dir` (created); `config` is the scenario file, named in report.md.
void writeSimReport(const std::string& dir, const std::string& config, const Scenario& scenario, const SimulationResult& result);

}  // namespace asv::app::report
