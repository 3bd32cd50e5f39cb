// SPDX-License-Identifier: GPL-2.0-or-later
// Calibration of a camera's revolute joint (docs/active.md §4): with the hand still and a target in
// view, the camera's relative motions about one joint are rotations about a fixed line (screws of
// zero pitch). In quaternion form each relative motion's rotation is cos(d/2) + sin(d/2) u, so the
// axis u is the principal direction of the vector parts; the line's point p solves (I - R_k) p = t_k
// by least squares. Both are found in the target's frame and carried into the hand frame {E} by the
// camera's pose at the reference setting (the setting of the rig calibration, the joint's
// kinematic zero), which also fixes the encoder's zero offset: offset = reading - angle.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "geometry/pose.h"

namespace asv {

/// One view: the encoder reading of the joint (rad) and the target's pose in the camera.
struct JointView {
  double reading_rad = 0;
  Pose cMo;
  /// The hand's station: views of one station share the hand's pose (the closed form uses the
  /// reference's station; the refinement all of them, each with a target pose of its own).
  int station = 0;
  /// Optional: the target's points (its frame, m) and their undistorted normalised image
  /// coordinates in this view. When every view has them, the fit is refined on the reprojection
  /// error of all views together (the target's pose and the line; each view's angle is its
  /// reading less the reference's, the encoders being far finer than a monocular pose).
  std::vector<Eigen::Vector3d> object;
  std::vector<Eigen::Vector2d> normalised;
};

struct JointAxisFit {
  Eigen::Vector3d axis_in_E = Eigen::Vector3d::UnitZ();  ///< unit; oriented so a positive reading turns positively
  Eigen::Vector3d point_in_E = Eigen::Vector3d::Zero();  ///< the point of the line nearest the reference camera's centre (m)
  /// The reading at the kinematic zero (a joint angle is reading - offset): the reference view's
  /// reading when refined; the closed form averages reading - fitted angle over the views.
  double zero_offset_rad = 0;
  double gain = 1;              ///< fitted angle per unit of reading (1: the encoder's scale is right)
  /// Residuals of the model against the views: angle (fitted angle vs reading - offset), the
  /// rotation's axis off the line's direction, and the translation's part not explained by a pure
  /// rotation about the line (including any pitch).
  double angle_rms_rad = 0, axis_rms_rad = 0, translation_rms_m = 0;
  int views = 0;
  bool refined = false;          ///< refined on the reprojection error (all views had points)
  int stations = 1;              ///< hand stations the refinement used
  double reprojection_rms = 0;   ///< after refinement, normalised image units (x focal length: pixels)
};

/// Fits the joint from `views` (the hand still, only this joint moving between them), of which
/// views[reference] was taken at the kinematic zero, where the camera's pose in {E} is eMc_zero:
/// the closed form above, then (with points) Levenberg-Marquardt on the reprojection error.
/// Throws asv::InputError for fewer than 3 views, a bad reference index or non-finite data, and
/// asv::DegenerateError when the rotations span less than 2 deg (no axis to see) or contradict a
/// single fixed axis by more than 5 deg (not one revolute joint).
JointAxisFit fitJointAxis(const std::vector<JointView>& views, std::size_t reference, const Pose& eMc_zero);

/// How far a fitted line is from the true one: the angle between the directions, and the distance
/// from `true_point` (a point of the true line) to the fitted line.
struct LineError {
  double direction_rad = 0, point_m = 0;
};
LineError lineError(const Eigen::Vector3d& axis, const Eigen::Vector3d& point, const Eigen::Vector3d& true_axis, const Eigen::Vector3d& true_point);

}  // namespace asv
