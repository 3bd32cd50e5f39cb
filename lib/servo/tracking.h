// SPDX-License-Identifier: GPL-2.0-or-later
// Tracking a moving target: the target's motion in {R} estimated from the stereo (or monocular)
// poses by TargetFilter, predicted to the instant each command acts, and a PBVS law with the
// target's own motion fed forward, so that the steady-state lag to a target at constant velocity
// goes to zero rather than to v / lambda. Multi-rate: measurements arrive at the camera rate,
// commands are asked for at the arm's rate, between frames from the prediction. docs/tracking.md.
#pragma once

#include <Eigen/Core>

#include "servo/components.h"
#include "servo/pbvs.h"
#include "servo/target_filter.h"

namespace asv {

struct TrackingOptions {
  TargetFilterOptions filter;
  /// Measurement noise (1 sigma) of the target pose along camera 1's axes: lateral (x, y) and depth
  /// (z), and of its rotation; stereo and monocular. Used as the Kalman measurement covariance.
  double stereo_lateral_mm = 0.3, stereo_depth_mm = 0.5, stereo_rotation_deg = 0.15;
  double mono_lateral_mm = 0.3, mono_depth_mm = 1.5, mono_rotation_deg = 0.4;
  bool feedforward = true;            ///< false: the prediction only (an ablation)
  double feedforward_decay_s = 0.5;   ///< target unseen: the predicted motion fades with this time constant
  double max_speed_unseen_m_s = 0.2;  ///< target unseen: camera 1's speed is capped at this
  double max_position_sigma_mm = 25;  ///< the prediction is followed while its worst 1 sigma stays below this; then stop
};

class TrackingController {
 public:
  TrackingController(const ScrewChain& robot, const Pose& eMc1, const Pose& cdMo, const PbvsOptions& pbvs, const TrackingOptions& options,
                     double converged_translation_mm, double converged_rotation_deg);

  /// The estimate of a frame whose exposure was centred on time t (s), with the joints q measured
  /// then. An empty estimate marks the target unseen from t on. Frames must come in time order.
  void measurement(double t, const Eigen::VectorXd& q, const TargetEstimate& estimate);
  /// The same from a filter state computed elsewhere (the estimator node's, over LCM): `seen` as
  /// measurement() would have set it, with `cameras` cameras.
  void assign(const TargetFilter::State& state, bool seen, int cameras);
  /// No news of the target (its state stream stopped): follow the prediction as for an unseen one.
  void unseen();
  /// The command that acts from time t on, for the joints q at t: PBVS on the predicted c1Mo plus the
  /// fed-forward target twist; `converged` on the predicted error (a caller stops on it for a
  /// static target only). `dt` is the time until the next command (the joint-limit look-ahead).
  ServoController::Output command(double t, const Eigen::VectorXd& q, double dt);

  const TargetFilter& filter() const { return filter_; }
  /// Whether the newest frame saw the target: a measurement the filter's gate accepted.
  bool seen() const { return seen_; }
  /// The prediction the last command used, and the measurements received so far.
  const TargetFilter::State& lastPrediction() const { return prediction_; }
  int iterations() const { return iterations_; }
  const Pose& cdMo() const { return cdMo_; }
  /// The covariance given to the filter for an estimate from `cameras` cameras with camera 1 at rMc1.
  PoseCovariance measurementCovariance(int cameras, const Pose& rMc1) const;

 private:
  const ScrewChain& robot_;
  PbvsController pbvs_;
  Pose eMc1_, cdMo_;
  TrackingOptions options_;
  double conv_t_mm_, conv_r_deg_;
  TargetFilter filter_;
  TargetFilter::State prediction_;
  bool seen_ = false;          ///< the newest frame had the target
  bool was_unseen_ = false;    ///< since the last seen frame, a frame without it
  int last_cameras_ = 0;
  int iterations_ = 0;
};

}  // namespace asv
