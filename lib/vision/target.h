// SPDX-License-Identifier: GPL-2.0-or-later
// Calibration targets and their geometry in the target frame {o} (z = 0 on the target plane).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace asv {

struct TargetSpec {
  enum class Kind { Chessboard, AprilTag };
  Kind kind = Kind::Chessboard;
  int cols = 0, rows = 0;      ///< chessboard inner corners
  double square_m = 0.0;       ///< chessboard square side
  std::string family;          ///< AprilTag family, e.g. "36h11"
  double tag_size_m = 0.0;     ///< AprilTag black square side (ViSP's definition)
};

/// "chessboard:COLSxROWS:SQUARE_M" or "apriltag:36h11:SIZE_M"; throws asv::InputError naming
/// the part that is wrong (sizes in metres: a value above 2 looks like millimetres).
TargetSpec parseTargetSpec(const std::string& text);

/// Chessboard inner corners in OpenCV's detection order: row i, column j at (j s, i s, 0).
std::vector<Eigen::Vector3d> chessboardPoints(const TargetSpec& spec);

}  // namespace asv
