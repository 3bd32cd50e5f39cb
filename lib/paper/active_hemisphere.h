// SPDX-License-Identifier: GPL-2.0-or-later
// The paper's hemisphere (section 5, 325 points at pose P) seen by cameras on their own joints
// (docs/active.md): reconstructed with c2Mc1 from the believed camera joints and their encoder
// readings at seeded joint settings, against the same cameras as a fixed calibrated rig. This room
// sits above servo for it (the scenario's active cameras).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "paper/reference_setup.h"
#include "sim/rig_calibration.h"
#include "sim/scenario.h"

namespace asv::paper {

struct JointSettingReconstruction {
  Eigen::VectorXd theta1_rad, theta2_rad;  ///< the true camera joint angles
  PoseDistance eMc1_error, c2Mc1_error;    ///< the believed rig at this setting against the truth
  double max_error_m = 0;                  ///< over the hemisphere, in {R}
  std::size_t not_ok = 0;                  ///< points whose reconstruction is not PointStatus::Ok
  std::size_t outside_images = 0;          ///< points outside either camera's image (reconstructed all the same)
  /// The same cameras at this setting as a fixed calibrated rig: each camera's pose in {E} off by
  /// the fixed rig's calibration error (eMci_true(0)^-1 eMci, carried in the camera frame). Its
  /// max error, and max_error_m over it: what the joints add, the geometry being the same.
  double fixed_max_error_m = 0;
  double ratio = 0;
  PoseDistance fixed_c2Mc1_error;          ///< that fixed rig's c2Mc1 at this setting against the truth
  /// The ideal joints on the fixed rig: the fixed rig's eMci(0), turned by the TRUE joints (their
  /// lines, seen from the camera, as a calibration from camera views finds them) at the TRUE angles.
  /// Its error is the fixed rig's, turned with the camera: as large, in another direction. Against
  /// it, max_error_m shows what the joints' calibration and readings add, and nothing else.
  double turned_max_error_m = 0;
  double turned_ratio = 0;
};

struct ActiveHemisphereResult {
  std::size_t points = 0;                  ///< of the hemisphere (325 for the paper's)
  /// The fixed rig: the cameras at the kinematic zero, the rig the controller believes there.
  JointSettingReconstruction fixed;
  std::vector<JointSettingReconstruction> settings;
  double worst_max_error_m = 0;            ///< the largest max_error_m over the settings
  double worst_ratio = 0;                  ///< the largest of the settings' ratio
  double worst_turned_ratio = 0;           ///< the largest of the settings' turned_ratio
};

/// The paper's robot, target, pose P and hemisphere from `paper`, with `scenario`'s cameras on its
/// TRUE camera mounts (the pixels) and its believed joints on its calibrated eMc1 / eMc2 (the
/// reconstruction), at `settings` joint settings drawn uniformly within +-span_deg (at most 80 % of
/// each joint's limits) from `seed`, each read through the scenario's encoders (offset and noise).
/// The fixed rig compared with is `fixed_rig` (the rig calibration's eMc1 / eMc2) when given, else
/// the scenario's eMc1 / eMc2 (which are then the joints' eMci(0) as well).
/// Throws asv::InputError for a scenario without camera joints or settings < 1, and
/// asv::DegenerateError if a hemisphere point falls behind a camera.
struct FixedRig {
  Pose eMc1, eMc2;
};
ActiveHemisphereResult reconstructHemisphereWithCameraJoints(const ReferenceSetup& paper, const Scenario& scenario, int settings,
                                                             double span_deg, std::uint64_t seed, const FixedRig* fixed_rig = nullptr);

/// `asv calibrate-sim`'s second half for cameras on joints: each joint from views about it alone on
/// the rig just calibrated (`rig`, the cameras' poses at the kinematic zero), optionally every joint
/// refined together on `views` (the rig's, from calibrateRigInSimulation, and the joints'), then the
/// paper's hemisphere with c2Mc1 from the calibrated joints against the fixed rig.
struct ActiveCalibrationOptions {
  JointCalibrationOptions joints;
  bool refine_together = false;
  ActiveRigOptions together;
  int hemisphere_settings = 0;    ///< 0: no hemisphere
  bool exact_encoders = false;    ///< the hemisphere's encoders read without noise
};
struct ActiveCalibrationRun {
  std::vector<JointCalibrationResult> joints;               ///< the joints as the scenario now believes them
  std::optional<ActiveRigCalibrationResult> together;       ///< with refine_together
  std::optional<ActiveHemisphereResult> hemisphere;         ///< with a paper set-up and settings > 0
};
/// Throws asv::InputError for a scenario without camera joints or an even joint_settings count.
ActiveCalibrationRun calibrateActiveCamerasInSimulation(const Scenario& scenario, const RigCalibrationResult& rig, const ActiveCalibrationOptions& options,
                                                        std::vector<ActiveRigView>& views, const ReferenceSetup* paper);

}  // namespace asv::paper
