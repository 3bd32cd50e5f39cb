// SPDX-License-Identifier: GPL-2.0-or-later
// Shared pieces of the `asv` subcommands: JSON layout of poses, default config lookup, output.
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "geometry/pose.h"
#include "json/json.h"

namespace asv::app {

/// `relative` under ./config/ if it exists there, else under the source tree's config/.
std::string defaultConfig(const std::string& relative);

/// Prints `j` as the one JSON object on stdout.
void printJson(const nlohmann::json& j);

/// `text` with every byte that is not printable UTF-8 (control characters, invalid or truncated
/// sequences) written as \xNN, and a note saying so: error messages quote the user's bytes.
std::string printableText(const std::string& text);
/// Of `names`, the nearest to `word` by edit distance (insertions, deletions, substitutions), or ""
/// when even the nearest differs in more than a third of its letters.
std::string nearestName(const std::string& word, const std::vector<std::string>& names);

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
void addStereoCalibrate(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addPaper(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addHandEye(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addCompare(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addPoses(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addTrack(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addSim(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addSimCompare(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addCalibrateSim(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addCameraJoints(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addNode(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addLaunch(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);
void addEcho(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out);

/// The options every LCM command shares: the URL, the scenario, channel overrides.
struct LcmOptions {
  std::string lcm_url;
  std::string config = defaultConfig("scenario/default.yaml");
  std::vector<std::string> channels;  ///< KEY=NAME (msg::Channels::withOverrides)
};
void addLcmOptions(CLI::App* app, LcmOptions& options);

/// Installs SIGINT/SIGTERM handlers (and ignores SIGPIPE); the flag they set.
const std::atomic<bool>& installStopSignals();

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

}  // namespace asv::app
