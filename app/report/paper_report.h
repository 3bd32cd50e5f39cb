// SPDX-License-Identifier: GPL-2.0-or-later
// Reports of `asv paper`: the section 5 reconstruction (Fig. 5/6) and the whole sensitivity study
// (Fig. 7-10, Monte Carlo): CSV, summary.json, gnuplot plots and a markdown page.
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "paper/study.h"

namespace asv::app::report {

/// DIR/points.csv, summary.json (`summary`), report.md and the Fig. 5/6 plots of one reconstruction,
/// mapped into {R} by rMe (at the reconstruction pose) and eMc1.
/// "ok 297, near_singular 28": the hemisphere's points by their status.
std::string statusCounts(const paper::ReconstructionReport& r);

void writeReconstructionReport(const std::string& dir, const paper::ReconstructionReport& r, const nlohmann::json& summary,
                               const std::string& rig_name, const Pose& rMe, const Pose& eMc1);

/// {"sweeps", "checks", "monte_carlo", "fig10_point_index"}: the study's figures.
nlohmann::json studyJson(const paper::Study& study);

/// DIR/index.md with each plot next to the paper's claim, the CSVs behind them, summary.json and
/// DIR/reconstruction/.
void writeStudyReport(const std::string& dir, const paper::Study& study, const paper::StudyOptions& options);

/// The sweeps, checks and Monte Carlo levels as text.
void printStudy(std::ostream& out, const paper::Study& study);

}  // namespace asv::app::report
