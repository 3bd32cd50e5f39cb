// SPDX-License-Identifier: GPL-2.0-or-later
// The paper's section 5 simulation set-up (docs/math.md §6) and the reconstruction of its hemisphere.
// This room sits above robot, camera and stereo (and, later, calibration): it wires them the way
// the paper's experiment does.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "camera/camera_model.h"
#include "geometry/pose.h"
#include "robot/screw_chain.h"
#include "stereo/general_solution.h"

namespace asv::paper {

struct ReferenceSetup {
  ScrewChain robot;
  CameraModel camera1, camera2;
  Pose rMo, eMc1, eMc2;                      ///< A_RW, A_TC1, A_TC2 (true values)
  std::vector<Eigen::VectorXd> stations;     ///< joint angles (rad) S0..S3
  Eigen::VectorXd reconstruction_pose;       ///< P (rad)
  int grid_rows = 9, grid_cols = 9;
  double grid_pitch_m = 0.05;
  double hemisphere_radius_m = 0.2;
  double latitude_max_deg = 80, latitude_step_deg = 10, longitude_step_deg = 10;

  /// c2Mc1 = eMc2^-1 eMc1 (eq 18's A_C2C1).
  Pose c2Mc1() const { return eMc2.inverse() * eMc1; }
  StereoRig rig() const { return StereoRig(camera1, camera2, c2Mc1()); }
  /// Planar target points in {W} (z = 0), row-major from (-200, -200) mm.
  std::vector<Eigen::Vector3d> gridPoints() const;
  /// Hemisphere points in {W}: every latitude ring (0..max) x longitude, then the pole.
  std::vector<Eigen::Vector3d> hemispherePoints() const;
};

/// Loads config/paper/reference.yaml (paths inside relative to it); throws asv::InputError.
ReferenceSetup loadReferenceSetup(const std::string& file);

struct PointError {
  Eigen::Vector3d P_w;          ///< the true point in {W} (m)
  Eigen::Vector2d uv1, uv2;     ///< its (distorted) pixels
  StereoPoint stereo;           ///< the reconstruction in C1 with diagnostics
  Eigen::Vector3d error_r;      ///< A_RW P_w - A_RT A_TC1 P_c1, in {R} (m)
};

struct ReconstructionReport {
  std::vector<PointError> points;
  double max_error_m = 0.0;                                    ///< max |error| over the points
  Eigen::Vector3d max_abs_error_m = Eigen::Vector3d::Zero();   ///< per axis, in {R}
  std::size_t not_ok = 0;                                      ///< points with status other than Ok
};

/// Projects the hemisphere into both cameras at pose P with the given (true) rig and cameras,
/// reconstructs every point with `rig_used` / `eMc1_used`, and maps the result into {R}.
ReconstructionReport reconstructHemisphere(const ReferenceSetup& truth, const StereoRig& rig_used, const Pose& eMc1_used,
                                           const StereoOptions& options);

}  // namespace asv::paper
