// SPDX-License-Identifier: GPL-2.0-or-later
// A servo scenario (config/scenario/*.yaml): the arm, both cameras, the TRUE rig the renderer uses,
// the rig the controller believes, the tag, the desired pose and the loop's settings. Reading one
// is quick; a scenario whose rig comes from the simulated calibration run says so
// (calibration_to_run), and runScenarioCalibration (sim/rig_calibration.h) performs it.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "calibration/hand_eye.h"
#include "sim/active_scenario.h"
#include "camera/camera_model.h"
#include "robot/screw_chain.h"
#include "servo/components.h"
#include "sim/camera_sim.h"
#include "servo/pbvs.h"
#include "sim/target_motion.h"
#include "servo/tracking.h"
#include "vision/renderer.h"
#include "vision/target.h"

namespace asv {

/// How the simulated calibration run takes its views (sim/rig_calibration.h).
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

/// What the simulated calibration run found, against the TRUE rig.
struct RigCalibrationResult {
  Pose eMc1, eMc2, c2Mc1;
  PoseDistance error_eMc1, error_eMc2, error_c2Mc1;  ///< against the TRUE rig
  int views_used = 0;
  int views_unreachable = 0;   ///< no inverse kinematics solution within the joint limits
  int views_unseen = 0;        ///< a camera saw fewer than 4 tags
  double reprojection_rms_px[2] = {0, 0};
  HandEyeResult hand_eye1, hand_eye2;
};

/// The loop's clock (docs/tracking.md §3): frames at the camera rate, each exposed for exposure_s
/// and turned into a pose processing_s after its exposure ends; commands at control_rate_hz, each
/// acting command_delay_s after it was computed. All zero and control at the camera rate: the
/// frame-synchronous loop (a static target's default).
struct LoopTiming {
  double control_rate_hz = 0;  ///< 0: one command per frame, at the frame
  double exposure_s = 0, processing_s = 0, command_delay_s = 0;
  bool synchronous() const { return control_rate_hz == 0 && exposure_s == 0 && processing_s == 0 && command_delay_s == 0; }
};

enum class ControllerKind { Pbvs, Tracking };
enum class CameraMode { Stereo, Mono };
const char* toString(ControllerKind k);
const char* toString(CameraMode m);

// One per run, its fields grouped by what they configure rather than packed (32 bytes of padding
// in a 6 kB object).
struct Scenario {  // NOLINT(clang-analyzer-optin.performance.Padding)
  explicit Scenario(ScrewChain arm) : robot(std::move(arm)) {}
  std::string name;
  ScrewChain robot;
  CameraModel camera1, camera2;
  Pose eMc1_true, eMc2_true;  ///< what the renderer uses
  Pose eMc1, eMc2;            ///< what the controller believes (calibrated)
  int tag_id = 0;
  double tag_size_m = 0.1;
  Pose rMo;                   ///< the tag in the robot base
  Eigen::VectorXd q0;         ///< initial joints (rad)
  Pose cdMo;                  ///< desired tag pose in camera 1
  double dt_s = 1.0 / 30.0;   ///< camera period = control period
  int max_steps = 600;
  double converged_translation_mm = 0.5, converged_rotation_deg = 0.5;
  RenderOptions render;
  double detector_decimate = 2.0;
  double detector_quad_sigma = 0.0;
  /// `render: {scene: ...}`: the realistic scene (photographs, lighting, distractors); without it
  /// the tag alone on a uniform gray field.
  bool realistic = false;
  /// `render: {sparse_regions: false}`: a tracked tag's region is drawn whole rather than as the
  /// pixels the detector reads (the same detections, slower: for comparison).
  bool sparse_regions = true;
  /// `render: {survey_period: N}`: every N-th frame the realistic scene's cameras look over their
  /// whole image too (StereoCameraSim), to notice a tag of the target's id coming into view.
  int survey_period = 16;
  SceneOptions scene_options;
  std::vector<std::string> scene_photo_files;  ///< the photographs scene_options.photos came from
  PbvsOptions pbvs;
  int occlusion_start = -1, occlusion_end = -1;  ///< steps [start, end) where both views are blank (target occluded)

  TargetMotion target_motion;        ///< `target_motion:`; static by default
  double duration_s = 0;             ///< > 0: run this long (a moving target never stops at convergence)
  double tracking_settle_s = 2.0;    ///< tracking figures from target_motion.start_s + this to the end
  /// "tracked": the TRUE error within these for 95 % of the window's frames (TrackingFigures)
  double tracking_tolerance_mm = 5.0, tracking_tolerance_deg = 1.0;
  LoopTiming timing;                 ///< `timing:`; a moving target without it gets movingTargetTiming()
  bool motion_blur = false;          ///< render the exposure's motion blur
  /// `command_shaping:` the controller's commands pass a jerk-limited ramp (JerkLimitedRamp) before
  /// the arm: a robot with acceleration and jerk limits then never sees one broken. No effect on
  /// the ideal arm of a robot file without dynamics.
  bool command_shaping = true;
  ControllerKind controller = ControllerKind::Tracking;
  CameraMode cameras = CameraMode::Stereo;
  TrackingOptions tracking;          ///< `tracking:`: the filter's and controller's settings
  /// The number of frames the run takes at most: duration_s at the camera rate, else max_steps.
  int frames() const;
  bool moving() const { return target_motion.moves(); }
  /// The truth of the target at simulated time t.
  Pose rMoAt(double t) const { return target_motion.at(rMo, t); }

  std::string calibration_note = "the true rig (no calibration error)";  ///< where eMc1 / eMc2 come from
  /// Set while the scenario's `calibration:` block (without `rig:`) has not been run: eMc1 / eMc2
  /// are then still the true rig, and the estimator and the controller refuse the scenario.
  std::optional<RigCalibrationOptions> calibration_to_run;
  std::optional<RigCalibrationResult> calibration;  ///< the simulated calibration run, once it made eMc1 / eMc2

  /// `camera1_joints` / `camera2_joints` (docs/active.md): each camera on its own joints, the
  /// hand servoed to active->eMo_desired and gaze control turning the cameras. Null: the fixed rig.
  /// Shared and immutable: a changed copy (applyJointCalibration) gets an object of its own.
  std::shared_ptr<const ActiveCameras> active;
  /// The servoed frame's goal relative to the target: eMo_desired (active), else cdMo (camera 1).
  const Pose& servoGoal() const { return active ? active->eMo_desired : cdMo; }

  SceneSpec scene() const;  ///< what the renderer needs (TRUE rig)
  /// The estimator and the controller with the CALIBRATED rig; throw asv::InputError while
  /// calibration_to_run is set.
  StereoPoseEstimator makeEstimator() const;
  ServoController makeController() const;  ///< refers to `robot`: the scenario must outlive it
  TrackingController makeTrackingController() const;  ///< the same, for ControllerKind::Tracking
};

/// The timing of a moving target's loop when the scenario gives none: 1 kHz commands, 4 ms exposure,
/// 15 ms from the exposure's end to the pose, 1 ms for a command to reach the arm.
LoopTiming movingTargetTiming();

/// Reads config/scenario/*.yaml (paths relative to it); throws asv::InputError naming file and field.
/// Runs nothing: a `calibration:` block without `rig:` only sets calibration_to_run. A moving
/// target's path is checked against the arm's reach (inverse kinematics of the desired camera
/// pose every 0.1 s of the run): the error says when it leaves it.
/// `duration_s` > 0 runs that many simulated seconds instead of the file's duration_s (the reach of a
/// moving target is checked for it); 0 keeps the file's.
Scenario loadScenario(const std::string& file, double duration_s = 0);
/// The reach check alone (after changing a scenario in code): throws asv::InputError naming the
/// simulated time at which the desired camera pose has no inverse kinematics solution.
void checkReach(const Scenario& s);

}  // namespace asv
