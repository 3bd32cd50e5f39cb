// SPDX-License-Identifier: GPL-2.0-or-later
// The report of `asv sim`: summary.json, log.csv, limits.csv, the plots, the first and last
// frames with the detections drawn, and report.md.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "servo/simulation.h"

namespace asv::app::report {

/// {"scenario", "converged", "iterations", "sim_time_s", "final_estimated_error", "final_true_error",
///  "max_joint_velocity_deg_s", "steps_per_second", "states", "calibration"}.
nlohmann::json simSummary(const Scenario& scenario, const SimulationResult& result);

/// Writes the whole report into `dir` (created); `config` is the scenario file, named in report.md.
void writeSimReport(const std::string& dir, const std::string& config, const Scenario& scenario, const SimulationResult& result);

}  // namespace asv::app::report
