// SPDX-License-Identifier: GPL-2.0-or-later
#include "common.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "geometry/error.h"
#include <signal.h>
#include <unistd.h>

namespace asv::app {

std::string defaultConfig(const std::string& relative) {
  const std::filesystem::path local = std::filesystem::path("config") / relative;
  if (std::filesystem::exists(local)) return local.string();
  return (std::filesystem::path(ASV_SOURCE_DIR) / "config" / relative).string();
}

void printJson(const nlohmann::json& j) { std::cout << std::setprecision(17) << json::dump(j, 2) << std::endl; }

std::string nearestName(const std::string& word, const std::vector<std::string>& names) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const std::string& n : names) {
    std::vector<std::size_t> row(n.size() + 1);
    for (std::size_t j = 0; j <= n.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= word.size(); ++i) {
      std::size_t diag = row[0];
      row[0] = i;
      for (std::size_t j = 1; j <= n.size(); ++j) {
        const std::size_t up = row[j];
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (word[i - 1] == n[j - 1] ? 0 : 1)});
        diag = up;
      }
    }
    if (row[n.size()] < best_d) best_d = row[n.size()], best = n;
  }
  return best_d != std::string::npos && 3 * best_d <= std::max<std::size_t>(best.size(), 3) ? best : "";
}

std::string printableText(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  bool escaped = false;
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char c = byte(i);
    // Length of a well-formed UTF-8 sequence starting at i (RFC 3629: no overlongs, no surrogates).
    std::size_t n = 0;
    if (c >= 0x20 && c < 0x7f) n = 1;
    else if (c == '\n' || c == '\t') n = 1;
    else if (c >= 0xc2 && c <= 0xdf) n = 2;
    else if (c >= 0xe0 && c <= 0xef) n = 3;
    else if (c >= 0xf0 && c <= 0xf4) n = 4;
    bool ok = n > 0 && i + n <= text.size();
    for (std::size_t k = 1; ok && k < n; ++k) ok = (byte(i + k) & 0xc0) == 0x80;
    if (ok && n == 3) {
      const unsigned char c1 = byte(i + 1);
      ok = !(c == 0xe0 && c1 < 0xa0) && !(c == 0xed && c1 >= 0xa0);
    }
    if (ok && n == 4) {
      const unsigned char c1 = byte(i + 1);
      ok = !(c == 0xf0 && c1 < 0x90) && !(c == 0xf4 && c1 >= 0x90);
    }
    if (ok) {
      out.append(text, i, n);
      i += n;
    } else {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
      escaped = true;
      ++i;
    }
  }
  if (escaped) out += " (bytes that are not printable UTF-8 shown as \\xNN)";
  return out;
}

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

void addLcmOptions(CLI::App* app, LcmOptions& c) {
  app->add_option("--lcm-url", c.lcm_url, "LCM URL (default: $LCM_DEFAULT_URL); udpm gets ttl=0 and a 4 MiB receive buffer");
  app->add_option("--config", c.config, "Scenario YAML (robot, cameras, rig, tag, desired pose)")->capture_default_str();
  app->add_option("--channel", c.channels,
                  "Override a channel, KEY=NAME; keys: joint_state joint_command features1 features2 image1 image2 target_pose servo_status");
}

namespace {
std::atomic<bool> g_stop{false};
extern "C" void onStopSignal(int) { g_stop.store(true); }
}  // namespace

const std::atomic<bool>& installStopSignals() {
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
  return g_stop;
}

}  // namespace asv::app
