// SPDX-License-Identifier: GPL-2.0-or-later
// The simulated calibration run: the arm takes N views of an AprilGrid with both cameras (rendered
// with the TRUE rig), each image gives the grid pose (vpPose on the corners, undistorted with the
// camera model), hand-eye calibration gives eMc1 and eMc2, eq 18 the rig c2Mc1 - the whole image
// -> pose -> hand-eye -> rig chain a real calibration goes through, with its error known.
#pragma once

#include <string>

#include "calibration/active_rig.h"
#include "calibration/joint_axis.h"
#include "sim/scenario.h"

namespace asv {

/// Throws asv::DegenerateError when fewer than 3 usable views remain (with the counts). `views`
/// (if given) receives every used view of both cameras, at the kinematic zero, placement 0 (for
/// refineActiveRig).
RigCalibrationResult calibrateRigInSimulation(const Scenario& scenario, const RigCalibrationOptions& options = {},
                                              std::vector<ActiveRigView>* views = nullptr);

/// The simulated calibration of active cameras' joints (docs/active.md §4): the hand still at each
/// station (the first where the camera, joints at zero, has the scenario's goal view of the grid
/// centred on the tag; the others orbiting it); at each, each joint alone turned to `settings` angles evenly over +-span (the others at zero, the middle one
/// the kinematic zero); every view rendered with the TRUE mount, read through the encoders (offset
/// and noise), the grid pose by vpPose, then fitJointAxis on the calibrated eMci(0).
struct JointCalibrationOptions {
  TargetSpec grid = parseTargetSpec("aprilgrid:6x6:0.04:0.3");
  int settings = 11;              ///< odd: the middle one is the zero
  int stations = 4;               ///< hand poses: the goal view, then orbits of +-12 deg about the tag's x, y axes
  double span_deg = 25;           ///< at most, and within 80 % of the joint's limits
  RenderOptions render = [] { RenderOptions r; r.supersample = 1; r.noise_sigma = 1.0; return r; }();
  /// The joint is at rest while a view is taken: its encoder is read this many times and averaged
  /// (independent reading noise shrinks by the square root; a bias or quantisation would not).
  /// 256 (a quarter of a second of a 1 kHz encoder stream): the zero offsets, which set c2Mc1 at
  /// every setting, came out within 0.0012 deg over 10 joint calibrations, against 0.006 with 16.
  int readings_per_view = 256;
  std::uint64_t seed = 1;
};
struct JointCalibrationResult {
  int camera = 1, joint = 1;       ///< 1-based
  JointAxisFit fit;
  LineError error;                 ///< against the TRUE joint (axis, and the distance from its point)
  double zero_offset_error_rad = 0;
  int views_unseen = 0;            ///< settings where the grid gave no pose
};
/// Throws asv::InputError for a scenario without camera joints, asv::DegenerateError when a joint
/// has fewer than 3 usable views. `views` (if given) receives every used view, with all of its
/// camera's joint readings (each averaged as the one fitted), placement 1 (for refineActiveRig).
std::vector<JointCalibrationResult> calibrateCameraJointsInSimulation(const Scenario& scenario, const JointCalibrationOptions& options = {},
                                                                      std::vector<ActiveRigView>* views = nullptr);

/// All joints refined together (refineActiveRig) on the rig calibration's and the joint
/// calibration's views, from `calibrated`'s eMc1 / eMc2 and the joints' own fits, with the errors
/// against the truth.
struct ActiveRigCalibrationResult {
  ActiveRigRefinement refinement;
  std::vector<JointCalibrationResult> joints;  ///< `fit`'s line and offset replaced by the refined ones, errors against the truth
  std::vector<JointCalibrationResult> alone;   ///< the joints' own fits, as given
  Pose eMc1, eMc2;                             ///< refined, at the kinematic zero
  PoseDistance error_eMc1, error_eMc2, error_c2Mc1;  ///< at the kinematic zero, against the truth
};
ActiveRigCalibrationResult refineActiveRigInSimulation(const Scenario& calibrated, const std::vector<JointCalibrationResult>& joints,
                                                       const std::vector<ActiveRigView>& views, const ActiveRigOptions& options = {});
/// `scenario`'s believed rig at zero (eMc1, eMc2) and joints from the result.
void applyActiveRigCalibration(Scenario& scenario, const ActiveRigCalibrationResult& result);
/// The believed joints of `scenario` from the results (axes, points and zero offsets).
void applyJointCalibration(Scenario& scenario, const std::vector<JointCalibrationResult>& results);

/// Runs the calibration a scenario asks for (`calibration:` without `rig:`; several seconds of
/// rendering and detection) and gives its eMc1 / eMc2 to the controller's rig. Does nothing for a
/// scenario that asks for none. Throws as calibrateRigInSimulation.
void runScenarioCalibration(Scenario& scenario);

/// loadScenario, then runScenarioCalibration: the scenario as the estimator and the controller use it.
Scenario loadCalibratedScenario(const std::string& file, double duration_s = 0);  ///< duration_s: as loadScenario's

}  // namespace asv
