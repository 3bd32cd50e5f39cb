// SPDX-License-Identifier: GPL-2.0-or-later
// Shared pieces of the `asv` subcommands: JSON layout of poses, default config lookup, output.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "geometry/pose.h"

namespace asv::app {

/// {"translation_m": [...], "quaternion_wxyz": [...], "theta_u_rad": [...]} (ARCHITECTURE.md).
nlohmann::json poseJson(const Pose& p);

/// `relative` under ./config/ if it exists there, else under the source tree's config/.
std::string defaultConfig(const std::string& relative);

/// Prints `j` as the one JSON object on stdout.
void printJson(const nlohmann::json& j);

/// Parses "a,b,c" into doubles; throws asv::InputError naming `what` on a bad element.
std::vector<double> parseList(const std::string& text, const std::string& what);

/// Each subcommand registers itself and returns the function that runs it; `json` is its --json flag.
struct Subcommand {
  CLI::App* app = nullptr;
  std::function<int()> run;
  bool json = false;
};

void addFk(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addReconstruct(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addPaper(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addHandEye(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addCompare(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addPoses(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addSim(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addCalibrateSim(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addLcm(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);  // node, launch, echo

/// A progress bar on stderr, drawn only when stderr is a terminal (and never under --json).
class ProgressBar {
 public:
  ProgressBar(std::string label, bool enabled);
  void update(int done, int total);
  ~ProgressBar();

 private:
  std::string label_;
  bool enabled_;
  int last_percent_ = -1;
};

/// Runs gnuplot on `script` (written to `script_file`); returns false, with a reason, if gnuplot is
/// missing or fails. Plots are a convenience: the CSV/JSON beside them hold the figures.
bool runGnuplot(const std::string& script_file, const std::string& script, std::string& reason);

}  // namespace asv::app
