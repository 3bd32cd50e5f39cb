// SPDX-License-Identifier: GPL-2.0-or-later
// A simulated scenario's active cameras (docs/active.md): the TRUE mounts the renderer uses, the
// joints the estimator and the controller believe, the simulated encoders. What a real rig runs of
// them (the mounts, gaze, the joint layout) is lib/servo/active_cameras.h.
#pragma once

#include <Eigen/Core>
#include <random>
#include <vector>

#include "servo/active_cameras.h"

namespace asv {

/// The encoders of one camera's joints in the simulation: a reading is theta + zero offset + noise.
struct CameraEncoders {
  Eigen::VectorXd zero_offset_rad;    ///< one per joint
  Eigen::VectorXd noise_sigma_rad;    ///< one per joint (Gaussian, per reading)
  /// A reading of `theta`, drawn from `rng`.
  Eigen::VectorXd read(const Eigen::VectorXd& theta, std::mt19937_64& rng) const;
};

/// A scenario's active cameras: the TRUE mounts (the renderer), the joints the estimator and the
/// controller believe (placed on the calibrated eMci(0) of the scenario), the encoders, the start
/// and the servoed frame's goal.
struct ActiveCameras {
  CameraMount true1, true2;                ///< the truth
  std::vector<ScrewJoint> model_joints[2]; ///< believed joints of camera 1, 2 (nominal, or calibrated)
  Eigen::VectorXd model_zero_offset_rad[2];  ///< the believed zero offsets (a believed angle is reading - offset)
  CameraEncoders encoders[2];
  Eigen::VectorXd theta0[2];   ///< the true joint angles at the start
  Pose eMo_desired;            ///< the hand's goal relative to the target (the servoed frame is the hand)
  GazeOptions gaze;
  bool gaze_enabled = true;    ///< false: the joints hold theta0 (a fixed rig with joints, for comparison)
  std::uint64_t seed = 1;      ///< encoder noise
  const CameraMount& truth(int camera) const { return camera == 1 ? true1 : true2; }
  /// The believed mount of camera `camera` on its believed eMci(0).
  CameraMount model(int camera, const Pose& eMc_zero) const { return CameraMount(eMc_zero, model_joints[camera - 1]); }
  CameraJointLayout layout() const { return CameraJointLayout(true1.dof(), true2.dof()); }
  /// The believed angles of camera `camera` for an encoder reading.
  Eigen::VectorXd believed(int camera, const Eigen::VectorXd& reading) const {
    return reading - model_zero_offset_rad[camera - 1];
  }
};

}  // namespace asv
