// SPDX-License-Identifier: GPL-2.0-or-later
#include "calibration/dataset_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <regex>
#include <sstream>

#include "geometry/error.h"
#include "io/yaml_fields.h"

namespace asv {
namespace {
constexpr double kMaxTranslation = 20.0;  // m: a robot cell; larger values are almost surely mm

std::map<int, std::string> expandPattern(const std::string& pattern) {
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
}  // namespace

Pose readVispPoseYaml(const std::string& file) {
  const io::Field root = io::Field::load(file);
  const io::Field rows = root["rows"], cols = root["cols"];
  if (rows.number() != 6 || cols.number() != 1) root.fail("a vpPoseVector (rows: 6, cols: 1)");
  const io::Field data = root["data"];
  if (data.size() != 6) data.fail("6 values [tx, ty, tz, tux, tuy, tuz]");
  Eigen::Matrix<double, 6, 1> v;
  for (std::size_t i = 0; i < 6; ++i) {
    const io::Field e = data[i];
    v[static_cast<Eigen::Index>(i)] = e.node().IsSequence() ? e.vector(1)[0] : e.number();
  }
  if (v.head<3>().norm() > kMaxTranslation) {
    std::ostringstream msg;
    msg << "a translation in metres; |t| = " << v.head<3>().norm() << " m looks like millimetres";
    data.fail(msg.str());
  }
  if (v.tail<3>().norm() > M_PI + 1e-5) {
    std::ostringstream msg;
    msg << "a theta-u rotation in radians (|theta| <= pi); |theta| = " << v.tail<3>().norm() << " looks like degrees";
    data.fail(msg.str());
  }
  return {Quaternion::fromRotationVector(v.tail<3>()).normalized(), v.head<3>()};
}

void writeVispPoseYaml(const std::string& file, const Pose& pose, const std::string& comment) {
  const Eigen::Vector3d tu = pose.q.canonical().toRotationVector();
  std::ofstream f(file);
  if (!f) throw InputError(file + ": cannot write pose file");
  if (!comment.empty()) {
    std::istringstream lines(comment);
    std::string line;
    while (std::getline(lines, line)) f << "# " << line << "\n";
  }
  f << std::setprecision(17) << "rows: 6\ncols: 1\ndata:\n";
  for (double x : {pose.t.x(), pose.t.y(), pose.t.z(), tu.x(), tu.y(), tu.z()}) f << "  - [" << x << "]\n";
  if (!f) throw InputError(file + ": write failed");
}

PosePairs readPosePairs(const std::string& first_pattern, const std::string& second_pattern) {
  const std::map<int, std::string> a = expandPattern(first_pattern), b = expandPattern(second_pattern);
  PosePairs out;
  for (const auto& [i, f] : a) {
    const auto it = b.find(i);
    if (it == b.end()) {
      out.only_first.push_back(i);
      continue;
    }
    out.indices.push_back(i);
    out.rMe.push_back(readVispPoseYaml(f));
    out.cMo.push_back(readVispPoseYaml(it->second));
  }
  for (const auto& [i, f] : b) {
    if (!a.count(i)) out.only_second.push_back(i);
  }
  if (out.indices.empty()) {
    throw InputError("no index has both '" + first_pattern + "' (" + std::to_string(a.size()) + " files) and '" +
                     second_pattern + "' (" + std::to_string(b.size()) + " files)");
  }
  return out;
}

}  // namespace asv
