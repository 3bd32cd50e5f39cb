// SPDX-License-Identifier: GPL-2.0-or-later
// The simulated calibration run: the arm takes N views of an AprilGrid with both cameras (rendered
// with the TRUE rig), each image gives the grid pose (vpPose on the corners, undistorted with the
// camera model), hand-eye calibration gives eMc1 and eMc2, eq 18 the rig c2Mc1 - the whole image
// -> pose -> hand-eye -> rig chain a real calibration goes through, with its error known.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "calibration/hand_eye.h"
#include "servo/simulation.h"
#include "vision/target.h"

namespace asv {

struct RigCalibrationOptions {
  TargetSpec grid = parseTargetSpec("aprilgrid:6x6:0.04:0.3");
  Pose rMo;                           ///< the grid in {R}; identity: centred where the scenario's tag is, same orientation
  bool grid_at_tag = true;            ///< use the scenario's tag pose for the grid centre (ignores rMo)
  int views = 15;
  std::uint64_t seed = 1;
  double distance_min_m = 0.40, distance_max_m = 0.55;  ///< camera 1 to the grid centre
  double tilt_max_deg = 25.0;         ///< viewing direction from the grid normal
  double roll_max_deg = 20.0;         ///< about the optical axis
  RenderOptions render = [] { RenderOptions r; r.supersample = 1; return r; }();  ///< noise, blur...
  HandEyeOptions hand_eye;
};

struct RigCalibrationResult {
  Pose eMc1, eMc2, c2Mc1;
  PoseDistance error_eMc1, error_eMc2, error_c2Mc1;  ///< against the TRUE rig
  int views_used = 0;
  int views_unreachable = 0;   ///< no inverse kinematics solution within the joint limits
  int views_unseen = 0;        ///< a camera saw fewer than 4 tags
  double reprojection_rms_px[2] = {0, 0};
  HandEyeResult hand_eye1, hand_eye2;
};

/// Throws asv::DegenerateError when fewer than 3 usable views remain (with the counts).
RigCalibrationResult calibrateRigInSimulation(const Scenario& scenario, const RigCalibrationOptions& options = {});

/// Numeric inverse kinematics (damped least squares on the tool Jacobian) from q_start; false if it
/// does not reach rMe within 1e-9 m / 1e-9 rad or leaves the joint limits.
bool inverseKinematics(const ScrewChain& robot, const Pose& rMe, const Eigen::VectorXd& q_start, Eigen::VectorXd& q);

}  // namespace asv
