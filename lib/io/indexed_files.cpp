// SPDX-License-Identifier: GPL-2.0-or-later
#include "io/indexed_files.h"

#include <algorithm>
#include <filesystem>
#include <regex>
#include <vector>

#include "geometry/error.h"

namespace asv::io {

std::map<int, std::string> expandIndexedPattern(const std::string& pattern) {
  const std::filesystem::path p(pattern);
  const std::string name = p.filename().string();
  const std::regex field("%(0?[0-9]*)d");
  std::smatch m;
  if (!std::regex_search(name, m, field)) {
    throw InputError("pose pattern '" + pattern + "' has no integer field (expected e.g. pose_cPo_%d.yaml)");
  }
  const std::string prefix = m.prefix().str(), suffix = m.suffix().str();
  if (std::regex_search(suffix, field)) throw InputError("pose pattern '" + pattern + "' has more than one integer field");
  const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throw InputError("pose pattern '" + pattern + "': directory '" + dir.string() + "' not found");
  std::map<int, std::string> out;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string f = entry.path().filename().string();
    if (f.size() <= prefix.size() + suffix.size() || f.compare(0, prefix.size(), prefix) != 0 ||
        f.compare(f.size() - suffix.size(), suffix.size(), suffix) != 0) {
      continue;
    }
    const std::string digits = f.substr(prefix.size(), f.size() - prefix.size() - suffix.size());
    if (digits.empty() || digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), ::isdigit)) continue;
    out[std::stoi(digits)] = entry.path().string();
  }
  return out;
}

std::string resolveRelative(const std::string& base_file, const std::string& path) {
  std::filesystem::path p(path);
  if (p.is_relative()) p = std::filesystem::path(base_file).parent_path() / p;
  return p.string();
}

}  // namespace asv::io
