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

#include "servo/components.h"
#include "servo/scenario.h"

namespace asv {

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

/// The loop, to convergence or `max_steps`. Throws asv::InputError if the scenario's calibration
/// has not been run (see runScenarioCalibration).
SimulationResult runSimulation(const Scenario& scenario, const std::function<void(int, int)>& progress = {},
                               SimulationObserver* observer = nullptr);

}  // namespace asv
