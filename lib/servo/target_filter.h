// SPDX-License-Identifier: GPL-2.0-or-later
// The target's motion in {R} from its measured poses: a constant-velocity Kalman filter on the
// position of the tag centre and, in the tangent space of the rotation (a left perturbation
// exp([dtheta]) R, axes of {R}), on its orientation. Each block has the state (x, x-dot) per axis
// with white-noise acceleration; the two blocks are independent. Measurements come with their
// covariance; one whose innovation is improbable (Mahalanobis gate) is refused, and a run of
// refusals restarts the filter from the newest measurement. docs/tracking.md §2.
#pragma once

#include <Eigen/Core>

#include "geometry/pose.h"

namespace asv {

struct TargetFilterOptions {
  double acceleration_sigma_m_s2 = 0.1;        ///< process noise: white acceleration density sqrt(q) (m s^-1.5)
  double angular_acceleration_sigma_rad_s2 = 0.2;  ///< the same for the rotation (rad s^-1.5)
  double initial_velocity_sigma_m_s = 0.3;     ///< prior on the speed when the filter starts
  double initial_angular_velocity_sigma_rad_s = 1.0;
  double gate_chi2 = 16.27;                    ///< chi-square, 3 degrees of freedom, 0.999
  int restart_after_refusals = 3;              ///< consecutive refused measurements restart the filter
};

/// A measured target pose's covariance: position (m^2) and rotation (rad^2), both in {R}.
struct PoseCovariance {
  Eigen::Matrix3d position = Eigen::Matrix3d::Identity() * 1e-6;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity() * 1e-4;
};

class TargetFilter {
 public:
  explicit TargetFilter(const TargetFilterOptions& options = {});

  struct State {
    double t = 0;  ///< s
    Pose rMo;
    Eigen::Vector3d v = Eigen::Vector3d::Zero();  ///< tag centre velocity in {R} (m/s)
    Eigen::Vector3d w = Eigen::Vector3d::Zero();  ///< angular velocity in {R} (rad/s)
    Eigen::Matrix<double, 6, 6> P_position = Eigen::Matrix<double, 6, 6>::Zero();  ///< (p, v)
    Eigen::Matrix<double, 6, 6> P_rotation = Eigen::Matrix<double, 6, 6>::Zero();  ///< (dtheta, w)
    /// 1 sigma along the worst direction of the position (m).
    double positionSigma() const;
  };

  bool initialized() const { return initialized_; }
  /// Adds rMo measured at time t (s, not before the previous measurement). Returns false if the
  /// gate refused it. Throws asv::InputError for a non-finite pose or covariance, or a time that
  /// goes backwards.
  bool update(double t, const Pose& rMo, const PoseCovariance& R);
  /// The state predicted to time t (t >= the last measurement's time) without changing the filter.
  State predict(double t) const;
  const State& state() const { return x_; }
  void reset() { initialized_ = false; refusals_ = 0; }
  /// Takes a state computed elsewhere (another process's filter, received over LCM) as its own.
  void assign(const State& s) {
    x_ = s;
    initialized_ = true;
    refusals_ = 0;
  }
  int refused() const { return refused_total_; }
  /// Normalised innovation squared of the last accepted position measurement (chi-square, 3 dof
  /// when the filter is consistent).
  double lastNis() const { return last_nis_; }

 private:
  TargetFilterOptions options_;
  bool initialized_ = false;
  State x_;
  int refusals_ = 0, refused_total_ = 0;
  double last_nis_ = 0;
};

}  // namespace asv
