// SPDX-License-Identifier: GPL-2.0-or-later
#include "servo/tracking.h"

#include <cmath>

#include "geometry/error.h"
#include "geometry/units.h"

namespace asv {

TrackingController::TrackingController(const ScrewChain& robot, const Pose& eMc1, const Pose& cdMo, const PbvsOptions& pbvs,
                                       const TrackingOptions& options, double converged_translation_mm, double converged_rotation_deg)
    : robot_(robot),
      pbvs_(robot, eMc1, cdMo, pbvs),
      eMc1_(eMc1),
      cdMo_(cdMo),
      options_(options),
      conv_t_mm_(converged_translation_mm),
      conv_r_deg_(converged_rotation_deg),
      filter_(options.filter) {
  for (double v : {options.stereo_lateral_mm, options.stereo_depth_mm, options.stereo_rotation_deg, options.mono_lateral_mm,
                   options.mono_depth_mm, options.mono_rotation_deg, options.feedforward_decay_s, options.max_speed_unseen_m_s,
                   options.max_position_sigma_mm}) {
    if (!(v > 0) || !std::isfinite(v)) throw InputError("tracking controller: noise figures, decay, speed cap and sigma limit must be positive and finite");
  }
}

PoseCovariance TrackingController::measurementCovariance(int cameras, const Pose& rMc1) const {
  const bool stereo = cameras == 2;
  const double lat = (stereo ? options_.stereo_lateral_mm : options_.mono_lateral_mm) * 1e-3;
  const double depth = (stereo ? options_.stereo_depth_mm : options_.mono_depth_mm) * 1e-3;
  const double rot = (stereo ? options_.stereo_rotation_deg : options_.mono_rotation_deg) * kRadPerDeg;
  const Eigen::Matrix3d rRc = rMc1.rotation();
  PoseCovariance R;
  R.position = rRc * Eigen::Vector3d(lat * lat, lat * lat, depth * depth).asDiagonal() * rRc.transpose();
  R.rotation = rot * rot * Eigen::Matrix3d::Identity();
  return R;
}

void TrackingController::measurement(double t, const Eigen::VectorXd& q, const TargetEstimate& estimate) {
  robot_.checkJoints(q, "tracking controller joints");
  if (!estimate.c1Mo) {
    unseen();
    return;
  }
  const Pose rMc1 = robot_.forwardKinematics(q) * eMc1_;
  // A pose the filter's gate refused is no sighting: the target is unseen from t on, as for a
  // frame without it (the command follows the prediction, its speed capped).
  if (!filter_.update(t, rMc1 * *estimate.c1Mo, measurementCovariance(estimate.cameras, rMc1))) {
    unseen();
    return;
  }
  seen_ = true;
  last_cameras_ = estimate.cameras;
}

void TrackingController::assign(const TargetFilter::State& state, bool seen, int cameras) {
  filter_.assign(state);
  if (seen) {
    seen_ = true;
    last_cameras_ = cameras;
  } else {
    unseen();
  }
}

void TrackingController::unseen() {
  seen_ = false;
  was_unseen_ = true;
}

ServoController::Output TrackingController::command(double t, const Eigen::VectorXd& q, double dt) {
  robot_.checkJoints(q, "tracking controller joints");
  ServoController::Output out;
  out.qdot = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot_.dof()));
  out.state = ServoState::TargetLost;
  if (!filter_.initialized()) return out;
  const double t_last = filter_.state().t, t_now = std::max(t, t_last);
  // Unseen: the prediction's uncertainty grows with the time since the last measurement; past the
  // limit, stop (zero velocity, as PBVS does).
  if (!seen_ && filter_.predict(t_now).positionSigma() * 1e3 > options_.max_position_sigma_mm) {
    was_unseen_ = true;
    return out;
  }
  // Unseen and still trusted: follow a prediction whose motion fades, exp(-age / tau), so that the
  // camera slows down the longer it is blind: the constant-velocity path on a warped clock,
  // t_last + tau (1 - exp(-age / tau)), and its velocity faded alike.
  const double fade = seen_ ? 1.0 : std::exp(-(t_now - t_last) / options_.feedforward_decay_s);
  const double t_pred = seen_ ? t_now : t_last + options_.feedforward_decay_s * (1.0 - fade);
  prediction_ = filter_.predict(t_pred);
  prediction_.v *= fade;
  prediction_.w *= fade;
  ++iterations_;
  out.state = !seen_ ? ServoState::Predicting : was_unseen_ ? ServoState::Recovered : last_cameras_ == 2 ? ServoState::Servoing : ServoState::OneCamera;
  const Pose rMc1 = robot_.forwardKinematics(q) * eMc1_;
  const Pose c1Mo = rMc1.inverse() * prediction_.rMo;
  const PoseDistance e = distance(pbvs_.error(c1Mo), Pose());
  out.estimated_translation_mm = e.translation_m * 1e3;
  out.estimated_rotation_deg = e.rotation_rad * kDegPerRad;
  out.converged = seen_ && out.estimated_translation_mm < conv_t_mm_ && out.estimated_rotation_deg < conv_r_deg_;
  out.v_c = pbvs_.cameraVelocity(c1Mo);
  if (options_.feedforward) {
    // The twist of the frame that moves rigidly with the target and is at camera 1 now: camera 1
    // moving so keeps c1Mo constant; PBVS removes the remaining error.
    const Eigen::Vector3d v_point = prediction_.v + prediction_.w.cross(rMc1.t - prediction_.rMo.t);
    const Eigen::Matrix3d cRr = rMc1.rotation().transpose();
    out.v_c.head<3>() += cRr * v_point;
    out.v_c.tail<3>() += cRr * prediction_.w;
  }
  if (!seen_) {
    const double speed = out.v_c.head<3>().norm();
    if (speed > options_.max_speed_unseen_m_s) out.v_c *= options_.max_speed_unseen_m_s / speed;
  }
  if (!out.v_c.allFinite()) throw DegenerateError("tracking controller: a non-finite camera velocity");
  out.qdot = pbvs_.jointVelocities(q, out.v_c, dt);
  if (seen_) was_unseen_ = false;
  return out;
}

}  // namespace asv
