// SPDX-License-Identifier: GPL-2.0-or-later
// The deterministic in-process servo loop: the 6R arm carrying both cameras, an AprilTag in the
// scene, each step rendering both cameras (TRUE rig), detecting, estimating the target pose by
// stereo (CALIBRATED rig), and running PBVS at the camera rate.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>
#include <visp3/core/vpImage.h>

#include "camera/camera_model.h"
#include "robot/screw_chain.h"
#include "servo/components.h"
#include "servo/pbvs.h"
#include "vision/renderer.h"

namespace asv {

struct Scenario {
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
  PbvsOptions pbvs;
  int occlusion_start = -1, occlusion_end = -1;  ///< steps [start, end) where both views are blank (target occluded)

  std::string calibration_note = "the true rig (no calibration error)";  ///< where eMc1 / eMc2 come from
  std::shared_ptr<const struct RigCalibrationResult> calibration;        ///< the simulated calibration run, if one made them

  SceneSpec scene() const;  ///< what the renderer needs (TRUE rig)
};

/// Reads config/scenario/*.yaml (paths relative to it); throws asv::InputError naming file and field.
/// A `calibration:` block without `rig:` runs the simulated calibration (a few seconds) unless
/// `calibrate` is false (for components that use only the true rig: the arm and the cameras).
Scenario loadScenario(const std::string& file, bool calibrate = true);

struct StepLog {
  double time_s = 0;
  ServoState state = ServoState::Servoing;
  Eigen::Matrix<double, 6, 1> v_c = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::VectorXd q, qdot;
  double estimated_translation_mm = NAN, estimated_rotation_deg = NAN;
  double true_translation_mm = 0, true_rotation_deg = 0;
  Eigen::Vector3d camera_position_m = Eigen::Vector3d::Zero();  ///< true camera 1 in {R}
  int tags_seen = 0;  ///< cameras that detected the tag (0..2)
};

struct SimulationResult {
  std::vector<StepLog> log;
  bool converged = false;
  int iterations = 0;
  double sim_time_s = 0, wall_time_s = 0;
  double max_joint_velocity_deg_s = 0;
  vpImage<unsigned char> first1, first2, last1, last2;  ///< frames for the report
};

/// Sees every message of an in-process run as the LCM nodes would publish it (lib/messaging mirrors
/// them onto an LCM URL). utime is the simulated time in microseconds.
class SimulationObserver {
 public:
  virtual ~SimulationObserver() = default;
  virtual void jointState(std::int64_t /*utime*/, std::int64_t /*seq*/, const Eigen::VectorXd& /*q*/, const Eigen::VectorXd& /*qdot*/) {}
  virtual void features(std::int64_t /*utime*/, const CameraFeatures& /*f*/) {}
  virtual void frame(std::int64_t /*utime*/, const StereoCameraSim::Frame& /*f*/) {}
  virtual void targetPose(std::int64_t /*utime*/, std::int64_t /*seq*/, const TargetEstimate& /*e*/) {}
  virtual void command(std::int64_t /*utime*/, std::int64_t /*seq*/, std::int64_t /*pose_utime*/, const Eigen::VectorXd& /*qdot*/) {}
  virtual void status(std::int64_t /*utime*/, std::int64_t /*seq*/, const ServoController::Output& /*out*/, int /*iterations*/) {}
};

SimulationResult runSimulation(const Scenario& scenario, const std::function<void(int, int)>& progress = {},
                               SimulationObserver* observer = nullptr);

}  // namespace asv
