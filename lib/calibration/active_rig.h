// SPDX-License-Identifier: GPL-2.0-or-later
// Active cameras calibrated as one rig (docs/active.md §4, step 6): every camera joint's line
// refined on the reprojection error of every view of a static target, both cameras together.
// Views taken while the hand stood still at one station share the target's pose in {E}, whichever
// camera took them and at whatever joint setting: the rig calibration's stereo views (the joints at
// the kinematic zero by definition) and the joint calibration's sweeps, with the other camera
// looking too. So each camera's sweep is tied to the other camera through c2Mc1(0), and c2Mc1(θ) =
// eMc2(θ2)⁻¹ eMc1(θ1) is constrained wherever the views are. Like eq 18 it needs no hand pose, so
// an arm's absolute error does not enter. Camera 2's eMc2(0) and the zero offsets can be refined
// as well (ActiveRigOptions); measured, both came out worse than what they start from.
#pragma once

#include <Eigen/Core>
#include <array>
#include <utility>
#include <vector>

#include "geometry/pose.h"

namespace asv {

/// A camera joint as the model believes it: a line in {E} at the kinematic zero and the encoder
/// reading there (a joint angle is reading - zero_offset).
struct ActiveRigJoint {
  Eigen::Vector3d axis_in_E = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d point_in_E = Eigen::Vector3d::Zero();
  double zero_offset_rad = 0;
};

/// The two cameras: eMci(θ) = exp(ξ1 θ1) exp(ξ2 θ2) ... eMci(0), every ξ a pure rotation about its line.
struct ActiveRigModel {
  std::array<Pose, 2> eMc_zero;
  std::array<std::vector<ActiveRigJoint>, 2> joints;
  /// eMci at the readings; an empty `reading_rad` is the kinematic zero. Throws asv::InputError for a
  /// reading of the wrong size.
  Pose eMc(int camera, const Eigen::VectorXd& reading_rad) const;
};

/// One camera's view of the target.
struct ActiveRigView {
  int camera = 1;                  ///< 1 or 2
  int station = 0;                 ///< views of one station (the hand still, the target still) share the target's pose in {E}
  /// The camera's joint readings (rad), one per joint; empty: the joints at the kinematic zero (the
  /// rig calibration's views, which define it).
  Eigen::VectorXd reading_rad;
  Pose cMo;                        ///< the view's own target pose (the start of its station)
  std::vector<Eigen::Vector3d> object;      ///< target points, its frame (m)
  std::vector<Eigen::Vector2d> normalised;  ///< their undistorted normalised image coordinates
};

struct ActiveRigRefinement {
  ActiveRigModel model;
  std::vector<std::pair<int, Pose>> eMo;  ///< the target in {E}, per station (its id)
  /// Reprojection RMS (normalised image units; x focal length: pixels), before and after, all
  /// views and per camera.
  double rms_before = 0, rms_after = 0;
  double rms_after_camera[2] = {0, 0};
  std::size_t views = 0, points = 0;
  int parameters = 0, iterations = 0;
  bool converged = false;
  bool camera2_zero_refined = false;
  bool offsets_refined[2] = {false, false};
};

/// What is refined besides the stations' target poses and the joints' lines.
struct ActiveRigOptions {
  /// Camera 2's eMc2(0), i.e. c2Mc1(0) (camera 1's eMc1(0) is always held: it sets the frame, which
  /// views without hand poses cannot). Off by default: eq 18 on the rig calibration's stereo views
  /// gave c2Mc1(0) 4-5x closer to the truth than this reprojection fit (docs/active.md §4).
  bool refine_camera2_zero = false;
  /// The zero offsets, where a camera has views both at the kinematic zero and at readings (else
  /// offset and eMci(0) are one unknown). Off by default: with parallel pan axes their common part
  /// is nearly a rotation of the whole rig, and drifted 5x further than the readings at the zero.
  bool refine_zero_offsets = false;
};

/// Levenberg-Marquardt over every station's target pose in {E} and every joint's line (4
/// parameters), with what `options` adds, from `initial` (e.g. hand-eye's eMc1(0), eq 18's eMc2(0)
/// and each joint's own fit). A camera without views keeps its initial model. Throws
/// asv::InputError for no views, a bad view (camera not 1 or 2, a reading of the wrong size or not finite,
/// fewer than 4 points or mismatched point lists) or a bad initial model, and
/// asv::DegenerateError when a joint's readings span less than 2 deg over the views (its line
/// cannot be seen), or a camera with joints has fewer than 3 views.
ActiveRigRefinement refineActiveRig(const std::vector<ActiveRigView>& views, const ActiveRigModel& initial, const ActiveRigOptions& options = {});

}  // namespace asv
