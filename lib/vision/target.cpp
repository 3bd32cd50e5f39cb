// SPDX-License-Identifier: GPL-2.0-or-later
#include "vision/target.h"

#include <cmath>
#include <regex>

#include "geometry/error.h"

namespace asv {

TargetSpec parseTargetSpec(const std::string& text) {
  std::smatch m;
  TargetSpec s;
  const auto size = [&](const std::string& v, const std::string& what) {
    double x = 0;
    try {
      x = std::stod(v);
    } catch (const std::exception&) {
      throw InputError("target '" + text + "': " + what + " '" + v + "' is not a number (metres)");
    }
    if (!(x > 0) || !std::isfinite(x)) throw InputError("target '" + text + "': " + what + " must be > 0 (metres)");
    if (x > 2.0) throw InputError("target '" + text + "': " + what + " " + v + " m looks like millimetres; give metres");
    return x;
  };
  if (std::regex_match(text, m, std::regex("chessboard:([0-9]+)x([0-9]+):([^:]+)"))) {
    s.kind = TargetSpec::Kind::Chessboard;
    s.cols = std::stoi(m[1].str());
    s.rows = std::stoi(m[2].str());
    if (s.cols < 2 || s.rows < 2) throw InputError("target '" + text + "': a chessboard needs at least 2x2 inner corners");
    s.square_m = size(m[3].str(), "square size");
    return s;
  }
  if (std::regex_match(text, m, std::regex("apriltag:([0-9a-zA-Z]+):([^:]+)"))) {
    s.kind = TargetSpec::Kind::AprilTag;
    s.family = m[1].str();
    if (s.family != "36h11") throw InputError("target '" + text + "': only the 36h11 family is supported");
    s.tag_size_m = size(m[2].str(), "tag size");
    return s;
  }
  throw InputError("target '" + text + "': expected chessboard:COLSxROWS:SQUARE_M or apriltag:36h11:SIZE_M");
}

std::vector<Eigen::Vector3d> chessboardPoints(const TargetSpec& spec) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < spec.rows; ++i)
    for (int j = 0; j < spec.cols; ++j) pts.emplace_back(j * spec.square_m, i * spec.square_m, 0.0);
  return pts;
}

}  // namespace asv
