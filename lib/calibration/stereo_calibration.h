// SPDX-License-Identifier: GPL-2.0-or-later
// A stereo pair calibrated from its own views of a planar target (docs/calibration.md, "Stereo
// rig from image pairs"): each camera's intrinsics and lens (OpenCV's calibrateCamera as the start,
// or given and held fixed), c2Mc1 from the common target in every pair (eq 18: c2Mc1 = c2Mo c1Mo^-1)
// with a robust average, then one joint Levenberg-Marquardt refinement of both cameras, c2Mc1 and
// every pair's target pose c1Mo over all corners of both images, with the 1-sigma of every
// parameter from the Gauss-Newton covariance at the solution.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "camera/camera_model.h"
#include "geometry/pose.h"

namespace asv {

/// One pair: the target's points in its own frame and where each camera saw them.
struct StereoView {
  int index = 0;       ///< the pair's index in its file pattern
  std::string label;   ///< e.g. the two file names
  std::vector<Eigen::Vector3d> object;
  std::vector<Eigen::Vector2d> pixels1, pixels2;
  /// Other orders of pixels2 that a symmetric target allows (pixels2[order[i]] is then point i),
  /// e.g. a chessboard found turned by 180 deg in one camera. The order that agrees with the other
  /// pairs' c2Mc1 is kept; a pair no order of which agrees is refused.
  std::vector<std::vector<std::size_t>> alternative_orders2;
};

struct StereoCalibrationOptions {
  /// The lens model both cameras are calibrated with: None, BrownConrady or Rational.
  DistortionModel model = DistortionModel::BrownConrady;
  bool estimate_k3 = true;  ///< BrownConrady: k3 free (OpenCV's default) or held at 0
  /// Given cameras: their intrinsics and lens are held fixed; only c2Mc1 and the poses are solved.
  std::optional<CameraModel> camera1, camera2;
  int width1 = 0, height1 = 0, width2 = 0, height2 = 0;  ///< image sizes (required)
  double outlier_ratio = 4.0;  ///< a pair is a probable outlier above this many times the median pair RMS
  int max_iterations = 100;
};

/// 1-sigma of one camera's parameters (px; distortion in OpenCV's order, unitless).
struct IntrinsicsSigma {
  double fx = 0, fy = 0, u0 = 0, v0 = 0;
  Eigen::VectorXd distortion;
};

struct StereoUncertainty {
  double baseline_mm = 0.0;
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();     ///< of c2Mc1's rotation, about camera 2's axes
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();   ///< of c2Mc1's translation, per axis
  IntrinsicsSigma camera1, camera2;
};

struct StereoPairResult {
  int index = 0;
  std::string label;
  Pose c1Mo;                       ///< the target's pose in camera 1 after the refinement
  Pose c2Mc1_eq18;                 ///< this pair's own c2Mc1 (eq 18) from the initial poses
  double eq18_rotation_deg = 0.0;  ///< its distance from the robust average
  double eq18_translation_mm = 0.0;
  double rms1_px = 0.0, rms2_px = 0.0, rms_px = 0.0;
  std::vector<Eigen::Vector2d> residuals1, residuals2;  ///< measured - projected, per point
  int order = 0;           ///< camera 2's corner order kept: 0 as given, i alternative_orders2[i - 1]
  bool reordered() const { return order > 0; }
  bool outlier = false;    ///< rms_px above outlier_ratio x the median pair's
};

/// A pair left out, and why: skipped before the solve (no file, target not seen) or refused by it.
struct PairNote {
  int index = 0;
  std::string label, reason;
};

/// The RMS error (mm) of the target's edges (neighbouring corners one square / tag side apart)
/// between reconstructed points and the size they have on the target, and the RMS distance (mm) of
/// the points from their least-squares plane (servo/stereo_images.h: boardErrors).
struct BoardErrors {
  double square_edge_rms_mm = 0.0;
  double planarity_rms_mm = 0.0;
  std::size_t edges = 0;
};

/// One pair held out: the rest calibrated by asv and by OpenCV, its corners reconstructed with each.
struct HeldOutPair {
  int index = 0;
  std::string label;
  BoardErrors asv, opencv;
  double asv_baseline_mm = 0.0, opencv_baseline_mm = 0.0;
  std::vector<Eigen::Vector3d> object;    ///< the pair's target points
  std::vector<Eigen::Vector3d> points_m;  ///< reconstructed in camera 1 with asv's rig from the rest (NaN: unusable)
};

struct StereoCalibration {
  CameraModel camera1, camera2;
  Pose c2Mc1;
  Pose c2Mc1_initial;  ///< the robust eq-18 average the refinement started from
  double rms1_px = 0.0, rms2_px = 0.0, rms_px = 0.0;  ///< over all corners of the pairs used
  double initial_rms_px = 0.0;                        ///< before the joint refinement
  std::vector<StereoPairResult> pairs;
  std::vector<PairNote> refused;  ///< pairs whose corner order agrees with no other pair
  StereoUncertainty uncertainty;
  int iterations = 0;
  bool converged = false;
};

/// Throws asv::InputError for fewer than 3 views, a view with mismatched sizes or fewer than 6
/// points, missing image sizes, or given cameras of another size; asv::DegenerateError when fewer
/// than 3 pairs agree on c2Mc1 or the solve fails.
StereoCalibration calibrateStereo(const std::vector<StereoView>& views, const StereoCalibrationOptions& options);

/// OpenCV's pipeline on the same views: calibrateCamera per camera, then stereoCalibrate with them
/// as the guess (CALIB_USE_INTRINSIC_GUESS; CALIB_FIX_INTRINSIC with given cameras), the same lens
/// model. Views are taken in the order calibrateStereo kept (pass its reordered views).
struct OpenCvStereoCalibration {
  CameraModel camera1, camera2;
  Pose c2Mc1;
  double rms_px = 0.0;  ///< stereoCalibrate's RMS over both cameras
};
OpenCvStereoCalibration openCvStereoCalibrate(const std::vector<StereoView>& views, const StereoCalibrationOptions& options);

/// The views as calibrateStereo used them: refused pairs left out, camera 2's corners in the kept order.
std::vector<StereoView> viewsAsUsed(const std::vector<StereoView>& views, const StereoCalibration& calibration);

}  // namespace asv
