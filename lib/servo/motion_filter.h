// SPDX-License-Identifier: GPL-2.0-or-later
// The target's pose filtered under one of three motion models, for a tracker that must predict a
// manoeuvring target: cv, constant velocity (TargetFilter itself, the simulation's filter); ca,
// constant acceleration (white jerk) on the position and, in the tangent space of the rotation,
// on the orientation; imm, an interacting multiple model of the two (Blom & Bar-Shalom), which
// mixes them frame by frame by how well each explains the measurements. docs/capture.md.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "servo/target_filter.h"

namespace asv {

enum class MotionModel { ConstantVelocity, ConstantAcceleration, Interacting };
/// "cv", "ca", "imm"; asv::InputError naming the value otherwise.
MotionModel parseMotionModel(const std::string& name);
const char* toString(MotionModel model);

struct MotionFilterOptions {
  MotionModel model = MotionModel::ConstantVelocity;
  /// The cv model's settings (white acceleration, priors, gate); ca and imm take its gate, its
  /// restart rule and its velocity priors too.
  TargetFilterOptions cv;
  double jerk_sigma_m_s3 = 30.0;              ///< ca: white jerk density sqrt(q) (m s^-2.5)
  double angular_jerk_sigma_rad_s3 = 90.0;    ///< ca: the same for the rotation (rad s^-2.5)
  double initial_acceleration_sigma_m_s2 = 2.0;
  double initial_angular_acceleration_sigma_rad_s2 = 6.0;
  double switch_probability = 0.05;           ///< imm: a model's chance of handing over at each measurement
  /// imm: its constant-velocity model is the quiet one (a target between manoeuvres), whose white
  /// acceleration is far below cv's (tuned for motion that never stops changing).
  double quiet_acceleration_sigma_m_s2 = 0.2;
  double quiet_angular_acceleration_sigma_rad_s2 = 0.5;
};

class MotionFilter {
 public:
  /// Throws asv::InputError for a non-positive or non-finite density or prior, or a switch
  /// probability outside (0, 0.5].
  explicit MotionFilter(const MotionFilterOptions& options = {});
  bool initialized() const;
  /// The newest measurement's time (s).
  double time() const;
  /// Adds a pose measured at t (not before the previous one); false if the gate refused it (for
  /// imm: no model explains it). Throws asv::InputError as TargetFilter::update does.
  bool update(double t, const Pose& pose, const PoseCovariance& R);
  /// The pose predicted to t >= time() (imm: the models' mixture).
  Pose predict(double t) const;
  /// Normalised innovation squared of the last accepted position (imm: of the mixture's).
  double lastNis() const;
  /// imm: the probability of the constant-acceleration model now (cv: 0, ca: 1).
  double accelerationProbability() const;
  MotionModel model() const { return options_.model; }

  /// One kinematic block: (x, x', x'') per axis, its covariance.
  struct Block {
    Eigen::Matrix<double, 9, 1> x = Eigen::Matrix<double, 9, 1>::Zero();
    Eigen::Matrix<double, 9, 9> P = Eigen::Matrix<double, 9, 9>::Zero();
  };
  /// One model's state: the position block and the rotation's, whose first three states are the
  /// left perturbation of the nominal orientation q (zero between steps).
  struct ModelState {
    Block position, rotation;
    Quaternion q;
  };

 private:
  void start(double t, const Pose& pose, const PoseCovariance& R);
  /// `s` carried dt further by model k's dynamics.
  ModelState advanced(ModelState s, std::size_t k, double dt) const;
  bool updateOne(double t, const Pose& pose, const PoseCovariance& R);
  bool updateInteracting(double t, const Pose& pose, const PoseCovariance& R);
  /// Counts a refusal; restarts from the measurement after restart_after_refusals of them.
  bool refuse(double t, const Pose& pose, const PoseCovariance& R);
  MotionFilterOptions options_;
  std::optional<TargetFilter> cv_;  // model cv
  std::array<ModelState, 2> m_;     // ca: m_[1]; imm: m_[0] constant velocity (x'' = 0), m_[1] ca
  std::array<double, 2> mu_ = {0.5, 0.5};
  double t_ = 0.0, last_nis_ = 0.0;
  bool initialized_ = false;
  int refusals_ = 0;
};

}  // namespace asv
