// SPDX-License-Identifier: GPL-2.0-or-later
// The deterministic in-process servo loop: the 6R arm carrying both cameras, an AprilTag in the
// scene (still or moving), each frame rendering both cameras (TRUE rig), detecting, estimating the
// target pose by stereo (CALIBRATED rig), and the controller (PBVS, or tracking with a filter and
// feed-forward). A static target runs frame-synchronously (one command per frame, no delays); a
// moving one on the scenario's LoopTiming: exposure, processing and command delays, commands at the
// arm's rate between frames (docs/tracking.md §3).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>
#include <visp3/core/vpImage.h>

#include "servo/components.h"
#include "robot/arm_plant.h"
#include "sim/scenario.h"

namespace asv {

struct StepLog {
  double time_s = 0;
  ServoState state = ServoState::Servoing;
  Eigen::Matrix<double, 6, 1> v_c = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::VectorXd q, qdot;
  Eigen::VectorXd theta1, theta2;  ///< active cameras: the TRUE camera joints at the frame's opening (empty: fixed)
  /// The arm's plant: each joint's peak |commanded acceleration| / limit and |jerk| / limit over the
  /// frame period before this frame opened (empty for the ideal arm).
  Eigen::VectorXd acceleration_ratio, jerk_ratio;
  double estimated_translation_mm = NAN, estimated_rotation_deg = NAN;
  double true_translation_mm = 0, true_rotation_deg = 0;
  Eigen::Vector3d camera_position_m = Eigen::Vector3d::Zero();  ///< true camera 1 in {R}
  int tags_seen = 0;  ///< cameras that detected the tag (0..2)
  int cameras_used = 0;  ///< cameras the pose estimate came from (0: none; mono mode ignores camera 2)
  // The frame's clock (simulated s): exposure [time_s, time_s + exposure], its pose refers to
  // capture_s (mid-exposure), reaches the controller at available_s; the first command computed
  // from it acts at command_s (NaN: none did, e.g. the run ended first).
  double capture_s = 0, available_s = 0, command_s = NAN;
  double render_wall_s = 0;  ///< measured wall time of the frame's render (the slower camera)
  /// Measured wall time of the frame's parts (s): detection (the slower camera), the whole
  /// two-camera capture (render + detect on two threads), the search for a lost tag, the pose
  /// estimate, the controller, the observer (logging / mirroring), and the whole step (this frame's
  /// opening to the next's).
  double detect_wall_s = 0, capture_wall_s = 0, reacquire_wall_s = 0, estimate_wall_s = 0, control_wall_s = 0, observer_wall_s = 0,
         step_wall_s = 0;
  int foreign_detections = 0;  ///< detections the estimate ignored (other ids, the wrong size)
  int wrong_size = 0;          ///< of those: tags of the target's id and the wrong size
  bool ambiguous = false;      ///< a camera saw several tags of the target's id that stereo could not resolve
  // The target in {R}: truth at capture_s, and what the controller believed at its first command.
  Eigen::Vector3d target_true_m = Eigen::Vector3d::Zero(), target_velocity_true_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_estimated_m = Eigen::Vector3d::Constant(NAN), target_velocity_estimated_m_s = Eigen::Vector3d::Constant(NAN);
  /// The frame's pose estimate c1Mo minus the truth at capture_s, camera 1 axes (z: optical axis); NaN if none.
  Eigen::Vector3d estimate_error_c1_mm = Eigen::Vector3d::Constant(NAN);
  double estimate_rotation_error_deg = NAN;
};

/// How well a moving target was followed, over [from_s, to_s] (docs/tracking.md §4). The TRUE
/// error of camera 1 against the desired pose relative to the target, at each frame's capture.
struct TrackingFigures {
  double from_s = 0, to_s = 0;
  int frames = 0;  ///< in the window
  double rms_translation_mm = NAN, max_translation_mm = NAN, rms_rotation_deg = NAN, max_rotation_deg = NAN;
  int lost_steps = 0;     ///< frames of the window with the controller TARGET_LOST
  int unseen_steps = 0;   ///< frames of the window in which no camera used saw the tag
  double target_speed_m_s = 0;
  /// The pose estimate's error against the truth (every frame of the window with an estimate).
  double estimate_rms_depth_mm = NAN, estimate_rms_lateral_mm = NAN;
  int estimate_frames = 0;
  double velocity_rms_error_m_s = NAN;  ///< the estimated target velocity against the truth (tracking controller)
  /// Occlusion: frames from the tag's reappearance to its first detection, and seconds until the
  /// TRUE error is back within the tracking tolerance (NaN: no occlusion, or never).
  double reacquired_after_frames = NAN, back_in_tolerance_after_s = NAN;
  /// The share of the window's frames whose TRUE error is inside the tracking tolerance.
  double tracked_fraction = 0;
  /// The TRUE error inside the tolerance for at least kTrackedFraction of the window's frames.
  bool tracked = false;
  static constexpr double kTrackedFraction = 0.95;
};

/// The TRUE error of one frame at simulated time t_s.
struct TimedError {
  double t_s = 0, translation_mm = 0, rotation_deg = 0;
};
/// Sets from_s (start_s + settle), to_s, target_speed_m_s, frames and the RMS and max of the TRUE
/// error over the samples at or after from_s (NaN when there are none): the part of the figures the
/// in-process run and asv launch compute alike.
void scoreTrueError(const Scenario& scenario, const std::vector<TimedError>& samples, double to_s, TrackingFigures& f);

struct SimulationResult {
  std::vector<StepLog> log;
  bool converged = false;
  bool moving = false;                ///< a moving target: `tracking` holds the figures
  TrackingFigures tracking;
  LoopTiming timing;                  ///< the clock the run used
  ControllerKind controller = ControllerKind::Tracking;
  CameraMode cameras = CameraMode::Stereo;
  /// The run's verdict: a static target converged; a moving target tracked; an arm that stopped
  /// on a limit (limits: abort) never succeeds.
  bool succeeded() const { return !arm.aborted && (moving ? tracking.tracked : converged); }
  /// The arm's limit violations and peaks (robot/arm_plant.h; none for the ideal arm), and whether
  /// it stopped on one.
  PlantRecord arm;
  int iterations = 0;
  /// wall_time_s: the loop (frames) alone; setup_wall_s: building the renderers, detectors and
  /// controller before it.
  double sim_time_s = 0, wall_time_s = 0, setup_wall_s = 0;
  double max_joint_velocity_deg_s = 0;
  /// Realistic scene: the detection regions drawn as only the pixels the detector reads, and of
  /// them those drawn again whole (the detector found other than predicted): StereoCameraSim::sparseCounts.
  long sparse_regions = 0, sparse_redrawn = 0;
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
  /// True if frame() needs whole images (a realistic scene otherwise draws only what is detected).
  virtual bool wantsImages() const { return false; }
  /// The estimate of the servoed frame `parent`: "c1" (camera 1, the fixed rig; e.c1Mo is c1Mo) or
  /// "e" (the hand, active cameras; e.c1Mo holds eMo).
  virtual void targetPose(std::int64_t /*utime*/, std::int64_t /*seq*/, const TargetEstimate& /*e*/, const char* /*parent*/) {}
  /// Active cameras: both cameras' encoder readings at a frame's capture (camera 1's joints first,
  /// rad) and the rates the joints turn at then (rad/s).
  virtual void cameraJoints(std::int64_t /*utime*/, std::int64_t /*seq*/, const Eigen::VectorXd& /*reading*/, const Eigen::VectorXd& /*rates*/) {}
  virtual void command(std::int64_t /*utime*/, std::int64_t /*seq*/, std::int64_t /*pose_utime*/, const Eigen::VectorXd& /*qdot*/) {}
  virtual void status(std::int64_t /*utime*/, std::int64_t /*seq*/, const ServoController::Output& /*out*/, int /*iterations*/) {}
};

/// The loop, to convergence or `max_steps`. Throws asv::InputError if the scenario's calibration
/// has not been run (see runScenarioCalibration).
SimulationResult runSimulation(const Scenario& scenario, const std::function<void(int, int)>& progress = {},
                               SimulationObserver* observer = nullptr);

}  // namespace asv
