// SPDX-License-Identifier: GPL-2.0-or-later
#include "vision/target.h"

#include <cmath>
#include <regex>

#include "geometry/error.h"
#include "io/yaml_fields.h"

namespace asv {
namespace {
/// The whole of `v` as a number; false for anything else (trailing text, out of range).
bool wholeNumber(const std::string& v, double& x) {
  std::size_t used = 0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == v.size();
}
}  // namespace

std::string targetNotFoundHint(const TargetSpec& spec) {
  if (spec.kind != TargetSpec::Kind::Chessboard) return "";
  const std::string c = std::to_string(spec.cols), r = std::to_string(spec.rows);
  return " (chessboard:" + c + "x" + r + " asks for " + c + " x " + r + " inner corners, a board of " + std::to_string(spec.cols + 1) + " x " +
         std::to_string(spec.rows + 1) + " squares; a board of " + c + " x " + r + " squares is chessboard:" + std::to_string(spec.cols - 1) + "x" +
         std::to_string(spec.rows - 1) + ")";
}

TargetSpec parseTargetSpec(const std::string& text) {
  // libstdc++'s std::regex recurses per character: a long text would overflow the stack.
  if (text.size() > 4096) throw InputError("target spec of " + std::to_string(text.size()) + " characters: expected at most 4096");
  std::smatch m;
  TargetSpec s;
  const auto count = [&](const std::string& v) {
    if (v.size() > 4) throw InputError("target '" + text + "': " + v + " rows or columns, expected at most 9999");
    return std::stoi(v);
  };
  const auto size = [&](const std::string& v, const std::string& what) {
    double x = 0;
    if (!wholeNumber(v, x)) throw InputError("target '" + text + "': " + what + " '" + v + "' is not a number (metres)");
    if (!(x > 0) || !std::isfinite(x)) throw InputError("target '" + text + "': " + what + " must be > 0 (metres)");
    if (x > 2.0) throw InputError("target '" + text + "': " + what + " " + v + " m looks like millimetres; give metres");
    return x;
  };
  if (std::regex_match(text, m, std::regex("chessboard:([0-9]+)x([0-9]+):([^:]+)"))) {
    s.kind = TargetSpec::Kind::Chessboard;
    s.cols = count(m[1].str());
    s.rows = count(m[2].str());
    if (s.cols < 2 || s.rows < 2) throw InputError("target '" + text + "': a chessboard needs at least 2x2 inner corners");
    s.square_m = size(m[3].str(), "square size");
    return s;
  }
  if (std::regex_match(text, m, std::regex("apriltag:([0-9a-zA-Z]+):([^:]+)(?::([^:]*))?"))) {
    s.kind = TargetSpec::Kind::AprilTag;
    s.family = m[1].str();
    if (s.family != "36h11") throw InputError("target '" + text + "': only the 36h11 family is supported");
    s.tag_size_m = size(m[2].str(), "tag size");
    if (m[3].matched) {
      const std::string id = m[3].str();
      if (!std::regex_match(id, std::regex("[0-9]{1,3}")) || std::stoi(id) > 586) {
        throw InputError("target '" + text + "': tag id '" + id + "' (expected 0 .. 586, the ids of tag36h11)");
      }
      s.tag_id = std::stoi(id);
    }
    return s;
  }
  if (std::regex_match(text, m, std::regex("aprilgrid:([0-9]+)x([0-9]+):([^:]+):([^:]+)"))) {
    s.kind = TargetSpec::Kind::AprilGrid;
    s.family = "36h11";
    s.cols = count(m[1].str());
    s.rows = count(m[2].str());
    s.tag_size_m = size(m[3].str(), "tag size");
    if (!wholeNumber(m[4].str(), s.tag_spacing)) {
      throw InputError("target '" + text + "': spacing '" + m[4].str() + "' is not a number (a fraction of the tag size)");
    }
  } else if (std::regex_match(text, m, std::regex("aprilgrid:(.+\\.ya?ml)"))) {
    const io::Field root = io::Field::load(m[1].str());
    if (root.has("target_type") && root["target_type"].text() != "aprilgrid") {
      root["target_type"].fail("'aprilgrid' (this reader takes Kalibr's AprilGrid targets)");
    }
    s.kind = TargetSpec::Kind::AprilGrid;
    s.family = "36h11";
    s.cols = static_cast<int>(root["tagCols"].number(1, 100));
    s.rows = static_cast<int>(root["tagRows"].number(1, 100));
    s.tag_size_m = root["tagSize"].number(1e-4, 2.0);
    s.tag_spacing = root["tagSpacing"].number(0.0, 10.0);
    if (root.has("tagFamily") && root["tagFamily"].text() != "t36h11" && root["tagFamily"].text() != "36h11") {
      root["tagFamily"].fail("tag36h11 (the only family asv detects)");
    }
  } else {
    throw InputError("target '" + text +
                     "': expected chessboard:COLSxROWS:SQUARE_M, apriltag:36h11:SIZE_M, aprilgrid:COLSxROWS:SIZE_M:SPACING or aprilgrid:FILE.yaml");
  }
  if (s.cols < 1 || s.rows < 1 || s.cols * s.rows > 587) throw InputError("target '" + text + "': an AprilGrid of 1..587 tag36h11 tags");
  if (!(s.tag_spacing >= 0.125) || s.tag_spacing > 10) {
    throw InputError("target '" + text + "': tag spacing " + std::to_string(s.tag_spacing) +
                     " of the tag size; at least 0.125 (one bit cell) keeps neighbouring tags apart for the detector");
  }
  return s;
}

std::vector<Eigen::Vector3d> aprilGridTagCorners(const TargetSpec& spec, int id) {
  if (spec.kind != TargetSpec::Kind::AprilGrid || id < 0 || id >= spec.rows * spec.cols) return {};
  const double s = spec.tag_size_m, pitch = s * (1.0 + spec.tag_spacing);
  const int col = id % spec.cols, row = id / spec.cols;  // Kalibr order: row-major from the origin
  const double x = col * pitch, y = row * pitch;
  return {{x, y, 0}, {x + s, y, 0}, {x + s, y + s, 0}, {x, y + s, 0}};
}

Eigen::Vector3d aprilGridCentre(const TargetSpec& spec) {
  const double s = spec.tag_size_m, pitch = s * (1.0 + spec.tag_spacing);
  return {0.5 * ((spec.cols - 1) * pitch + s), 0.5 * ((spec.rows - 1) * pitch + s), 0.0};
}

std::vector<Eigen::Vector3d> chessboardPoints(const TargetSpec& spec) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < spec.rows; ++i)
    for (int j = 0; j < spec.cols; ++j) pts.emplace_back(j * spec.square_m, i * spec.square_m, 0.0);
  return pts;
}

}  // namespace asv
