// SPDX-License-Identifier: GPL-2.0-or-later
// The servo loop's components that a real rig runs, transport-free, each with a step function: the
// stereo pose estimator (CALIBRATED rig) and the PBVS controller, and what a camera delivers to them
// (CameraFeatures). The simulated cameras are lib/sim/camera_sim.h; runSimulation() (lib/sim) wires
// them by direct calls; the LCM nodes (lib/messaging) wrap the same classes one per process.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>
#include <visp3/core/vpImage.h>

#include "camera/camera_model.h"
#include "robot/screw_chain.h"
#include "robot/simulated_arm.h"
#include "servo/pbvs.h"
#include "stereo/general_solution.h"
#include "vision/detector.h"

namespace asv {

/// PREDICTING: the target is unseen and the tracking controller follows its predicted motion.
enum class ServoState { Servoing, OneCamera, TargetLost, Recovered, StalePose, Predicting };
const char* toString(ServoState s);

/// What one camera found in one frame.
struct CameraFeatures {
  int camera = 1;            ///< 1 or 2
  std::int64_t frame = 0;    ///< shared by the two cameras of a stereo frame
  int width = 0, height = 0;
  std::vector<TagDetection> detections;
};

struct TargetEstimate {
  std::optional<Pose> c1Mo;  ///< empty: target not measured this frame
  int cameras = 0;           ///< 2 stereo, 1 monocular, 0 none
  /// Detections the estimate did not use: other ids, and tags of the target's id whose stereo
  /// reconstruction has the wrong size (counted per camera's detection).
  int foreign = 0;
  int wrong_size = 0;        ///< of `foreign`: the target's id, the wrong size
  /// One camera saw several tags of the target's id that stereo could not tell apart: no estimate.
  bool ambiguous = false;
};

/// The target pose in camera 1 from the two cameras' features, with the CALIBRATED rig: stereo when
/// both see the tag, monocular (vpPose) when one does. Stateless. Only tags of the target's id and
/// size count: when the cameras see several tags of that id, each pair across the cameras is
/// reconstructed, and a pair whose rays meet (within 20 px) but whose mean edge is more than 15% off
/// the target's size is another tag; the pair of the right size is the target. A camera alone
/// cannot measure a size: of several candidates it keeps those the other camera does not contradict
/// (seeing nothing where the candidate's monocular pose puts the tag, well inside its image); if
/// more than one remains it gives no estimate (ambiguous).
class StereoPoseEstimator {
 public:
  StereoPoseEstimator(const CameraModel& camera1, const CameraModel& camera2, const Pose& eMc1, const Pose& eMc2, int tag_id,
                      double tag_size_m);
  /// Either camera's features may be missing (nullptr). A degenerate measurement counts as none.
  TargetEstimate estimate(const CameraFeatures* f1, const CameraFeatures* f2) const;
  /// One stereo estimate of the tag's corners projected at `c1Mo` (code and buffers warmed before
  /// the first real frame); returns its result, which a caller may check against `c1Mo`.
  TargetEstimate warmUp(const Pose& c1Mo) const;
  /// Active cameras: the rig of the next estimates, from the cameras' poses on the hand at the
  /// frame's capture. Throws asv::DegenerateError if the two optical centres coincide.
  void setRig(const Pose& eMc1, const Pose& eMc2);

 private:
  /// The candidates of camera k (0, 1) whose monocular pose is not contradicted by the other
  /// camera seeing nothing of the target's id where that pose would put it.
  std::vector<const TagDetection*> uncontradicted(int k, const std::vector<const TagDetection*>& candidates,
                                                  const std::vector<const TagDetection*>& seen_by_other) const;
  /// The pose from the detections chosen (both: stereo; one: that camera's alone; none: no
  /// estimate) into `out`; a degenerate or implausible one (not finite, behind camera 1) is none.
  void measure(const TagDetection* d1, const TagDetection* d2, TargetEstimate& out) const;
  CameraModel camera1_, camera2_;
  Pose eMc1_, eMc2_;
  StereoRig rig_;  ///< camera1_, camera2_ and c2Mc1 = eMc2^-1 eMc1
  int tag_id_;
  std::vector<Eigen::Vector3d> object_;
  double tag_size_m_;
};

/// PBVS with the CALIBRATED eMc1: a target estimate and the joints in, joint velocities out.
class ServoController {
 public:
  ServoController(const ScrewChain& robot, const Pose& eMc1, const Pose& cdMo, const PbvsOptions& options,
                  double converged_translation_mm, double converged_rotation_deg);
  struct Output {
    ServoState state = ServoState::TargetLost;
    Eigen::VectorXd qdot;                                           ///< rad/s; zero when lost or converged
    Eigen::Matrix<double, 6, 1> v_c = Eigen::Matrix<double, 6, 1>::Zero();  ///< camera 1 twist
    double estimated_translation_mm = NAN, estimated_rotation_deg = NAN;
    bool converged = false;
  };
  /// One control step. Target lost: zero velocity (never a jump); the next measured step is RECOVERED.
  Output step(const TargetEstimate& estimate, const Eigen::VectorXd& q, double dt);
  /// A step without a usable measurement (e.g. a stale pose): zero velocity in the given state.
  Output hold(ServoState state);
  const Pose& cdMo() const { return cdMo_; }
  int iterations() const { return iterations_; }

 private:
  const ScrewChain& robot_;
  PbvsController pbvs_;
  Pose cdMo_;
  double conv_t_mm_, conv_r_deg_;
  bool was_lost_ = false;
  int iterations_ = 0;
};

}  // namespace asv
