// SPDX-License-Identifier: GPL-2.0-or-later
// Calibration targets and their geometry in the target frame {o} (z = 0 on the target plane).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace asv {

struct TargetSpec {
  enum class Kind { Chessboard, AprilTag, AprilGrid };
  Kind kind = Kind::Chessboard;
  int cols = 0, rows = 0;      ///< chessboard inner corners; AprilGrid tags
  double square_m = 0.0;       ///< chessboard square side
  std::string family;          ///< AprilTag family, e.g. "36h11"
  double tag_size_m = 0.0;     ///< AprilTag black square side (ViSP's definition)
  double tag_spacing = 0.0;    ///< AprilGrid: gap between black squares / tag size (Kalibr's tagSpacing)
  int tag_id = -1;             ///< AprilTag: the one tag that is the target (-1: the first one detected)
};

/// "chessboard:COLSxROWS:SQUARE_M", "apriltag:36h11:SIZE_M[:ID]", "aprilgrid:COLSxROWS:SIZE_M:SPACING"
/// or "aprilgrid:FILE.yaml" (Kalibr's target YAML: target_type 'aprilgrid', tagCols, tagRows,
/// tagSize, tagSpacing); throws asv::InputError naming the part that is wrong (sizes in metres: a
/// value above 2 looks like millimetres).
TargetSpec parseTargetSpec(const std::string& text);

/// What to check when a target is found in no image: for a chessboard, that COLSxROWS counts inner
/// corners (a board of 10 x 7 squares is chessboard:9x6); "" for the other kinds.
std::string targetNotFoundHint(const TargetSpec& spec);

/// AprilGrid (Kalibr's layout, tag36h11, ids 0 .. rows*cols-1): tag id i sits in row i / cols,
/// column i % cols; the grid frame {o} has its origin at the outer corner of tag 0's black square,
/// x along the columns, y along the rows, z out of the printed face (so each tag's corners are in
/// ViSP's getTagsPoints3D order and orientation). Returns the four corners of tag `id`, or an empty
/// vector for an id outside the grid.
std::vector<Eigen::Vector3d> aprilGridTagCorners(const TargetSpec& spec, int id);
/// The tag centres' bounding box centre (the grid's centre) in {o}.
Eigen::Vector3d aprilGridCentre(const TargetSpec& spec);

/// Chessboard inner corners in OpenCV's detection order: row i, column j at (j s, i s, 0).
std::vector<Eigen::Vector3d> chessboardPoints(const TargetSpec& spec);

}  // namespace asv
