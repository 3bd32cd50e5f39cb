// SPDX-License-Identifier: GPL-2.0-or-later
#include "common.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "geometry/error.h"
#include <unistd.h>

namespace asv::app {

nlohmann::json poseJson(const Pose& p) {
  const Quaternion q = p.q.canonical();
  const Eigen::Vector3d tu = q.toRotationVector();
  return {{"translation_m", {p.t.x(), p.t.y(), p.t.z()}},
          {"quaternion_wxyz", {q.w, q.x, q.y, q.z}},
          {"theta_u_rad", {tu.x(), tu.y(), tu.z()}}};
}

std::string defaultConfig(const std::string& relative) {
  const std::filesystem::path local = std::filesystem::path("config") / relative;
  if (std::filesystem::exists(local)) return local.string();
  return (std::filesystem::path(ASV_SOURCE_DIR) / "config" / relative).string();
}

void printJson(const nlohmann::json& j) { std::cout << std::setprecision(17) << j.dump(2) << std::endl; }

std::vector<double> parseList(const std::string& text, const std::string& what) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || item.find_first_not_of(" \t", used) != std::string::npos || !std::isfinite(v)) {
      throw InputError(what + ": '" + item + "' is not a finite number (expected a comma-separated list)");
    }
    out.push_back(v);
  }
  return out;
}

ProgressBar::ProgressBar(std::string label, bool enabled) : label_(std::move(label)), enabled_(enabled && ::isatty(2)) {}

void ProgressBar::update(int done, int total) {
  if (!enabled_ || total <= 0) return;
  const int percent = 100 * done / total;
  if (percent == last_percent_) return;
  last_percent_ = percent;
  const int width = 30, filled = width * done / total;
  std::cerr << "\r" << label_ << " [" << std::string(static_cast<std::size_t>(filled), '#')
            << std::string(static_cast<std::size_t>(width - filled), ' ') << "] " << percent << "% (" << done << "/" << total << ")"
            << std::flush;
}

ProgressBar::~ProgressBar() {
  if (enabled_ && last_percent_ >= 0) std::cerr << "\n";
}

bool runGnuplot(const std::string& script_file, const std::string& script, std::string& reason) {
  {
    std::ofstream f(script_file);
    if (!f || !(f << script)) {
      reason = "cannot write " + script_file;
      return false;
    }
  }
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    reason = "gnuplot not found (install gnuplot-nox); the CSV files hold the data";
    return false;
  }
  const std::string cmd = "gnuplot '" + script_file + "' 2>'" + script_file + ".log'";
  if (std::system(cmd.c_str()) != 0) {
    reason = "gnuplot failed, see " + script_file + ".log";
    return false;
  }
  return true;
}

}  // namespace asv::app
