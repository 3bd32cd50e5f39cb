// SPDX-License-Identifier: GPL-2.0-or-later
#include "calibration/dataset_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include "geometry/error.h"
#include "io/indexed_files.h"
#include "io/yaml_fields.h"

namespace asv {
namespace {
constexpr double kMaxTranslation = 20.0;  // m: a robot cell; larger values are almost surely mm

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
  const std::map<int, std::string> a = io::expandIndexedPattern(first_pattern), b = io::expandIndexedPattern(second_pattern);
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

JointReadings readJointReadings(const std::string& file) {
  const io::Field root = io::Field::load(file);
  root.allowOnly({"unit", "reference", "views"});
  const std::string unit = root.has("unit") ? root["unit"].text() : "deg";
  if (unit != "deg" && unit != "rad") root["unit"].fail("deg or rad");
  const double to_rad = unit == "deg" ? M_PI / 180.0 : 1.0, turn = unit == "deg" ? 360.0 : 2 * M_PI;
  const auto integer = [](const io::Field& f, double min) {
    const double v = f.number(min, 1e9);
    if (v != std::floor(v)) f.fail("an integer >= " + std::to_string(static_cast<long>(min)));
    return static_cast<int>(v);
  };
  JointReadings out;
  const io::Field views = root["views"];
  if (views.size() < 3) views.fail("at least 3 views (the joint turned to 3 readings or more)");
  for (std::size_t k = 0; k < views.size(); ++k) {
    const io::Field v = views[k];
    v.allowOnly({"index", "reading", "station"});
    const int index = integer(v["index"], 0);
    if (std::find(out.indices.begin(), out.indices.end(), index) != out.indices.end()) v["index"].fail("an index not given before (" + std::to_string(index) + " is)");
    out.indices.push_back(index);
    out.reading_rad.push_back(v["reading"].number(-turn, turn) * to_rad);
    out.stations.push_back(v.has("station") ? integer(v["station"], 0) : 0);
  }
  out.reference_index = integer(root["reference"], 0);
  if (std::find(out.indices.begin(), out.indices.end(), out.reference_index) == out.indices.end()) {
    root["reference"].fail("the index of one of the views (the view at the kinematic zero)");
  }
  return out;
}

}  // namespace asv
