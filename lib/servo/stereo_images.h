// SPDX-License-Identifier: GPL-2.0-or-later
// A real stereo pair from its own images: the target's corners found in both images of every pair
// (chessboard or AprilGrid), the stereo calibration (calibration/stereo_calibration.h) beside
// OpenCV's on the same corners, leave-one-pair-out cross-validation, and the target reconstructed
// from two images with a calibrated rig.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "calibration/stereo_calibration.h"
#include "stereo/general_solution.h"
#include "vision/detector.h"
#include "vision/target.h"

namespace asv {

struct StereoImageSet {
  std::vector<StereoView> views;
  std::vector<PairNote> skipped;  ///< missing files, target not seen whole in both, unreadable
  int width1 = 0, height1 = 0, width2 = 0, height2 = 0;
};

/// Default solve options with the set's image sizes.
StereoCalibrationOptions stereoOptionsFor(const StereoImageSet& set);

/// The orders of a chessboard's corners that its symmetry allows besides the identity: turned by
/// 180 deg, and by +-90 deg for a square board. None for an AprilGrid (its tags have ids).
std::vector<std::vector<std::size_t>> symmetricOrders(const TargetSpec& spec);

/// Pairs by index from two printf patterns (one integer field each, e.g. 'left%02d.jpg'), from the
/// first index either pattern has to the last: a missing file, an unreadable image or a target not
/// found whole in both is listed in `skipped`. Throws asv::InputError for a pattern that matches no
/// file, images of different sizes within a camera (naming the file), or a target that is not a
/// chessboard or AprilGrid.
StereoImageSet loadStereoPairs(const std::string& left_pattern, const std::string& right_pattern, const TargetSpec& spec,
                               ChessboardCorners method = ChessboardCorners::SectorBased);

/// The board's errors (calibration/stereo_calibration.h) of reconstructed points against the target.
BoardErrors boardErrors(const std::vector<Eigen::Vector3d>& object, const std::vector<Eigen::Vector3d>& points, double edge_m);
/// The edge length boardErrors() measures: the square side or the tag side.
double targetEdge(const TargetSpec& spec);

/// Every corner of a pair reconstructed with a rig (the general solution, `method`): NaN where a
/// point is not usable; each point's status in `status` when given.
std::vector<Eigen::Vector3d> reconstructCorners(const StereoRig& rig, const StereoView& view, StereoMethod method = StereoMethod::Auto,
                                                std::vector<PointStatus>* status = nullptr);

/// Leave each pair out: calibrate on the others, reconstruct the held-out pair's corners, and its
/// board errors; the same folds with OpenCV's stereoCalibrate when `opencv` is set.
std::vector<HeldOutPair> crossValidateStereo(const std::vector<StereoView>& used, const StereoCalibrationOptions& options,
                                             double edge_m, bool opencv);

/// The target reconstructed from one image pair with a calibrated rig: corners found in both images,
/// camera 2's order matched to camera 1's (of the orders the target's symmetry allows, the one with
/// the smallest epipolar error), then triangulated. Throws asv::InputError for an unreadable image
/// or one whose size differs from its camera's, asv::DegenerateError when the target is not found
/// in both images.
struct ImagePairReconstruction {
  StereoView view;
  std::vector<Eigen::Vector3d> points_m;  ///< in camera 1, in the target's corner order
  std::vector<PointStatus> status;
  BoardErrors errors;
  bool reordered = false;
};
ImagePairReconstruction reconstructImagePair(const StereoRig& rig, const std::string& left_image, const std::string& right_image,
                                             const TargetSpec& spec, ChessboardCorners method = ChessboardCorners::SectorBased,
                                             StereoMethod stereo_method = StereoMethod::Auto);

}  // namespace asv
