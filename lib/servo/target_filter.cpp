// SPDX-License-Identifier: GPL-2.0-or-later
#include "servo/target_filter.h"

#include <Eigen/Dense>
#include <cmath>

#include "geometry/error.h"

namespace asv {
namespace {
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

/// Constant velocity over dt: F = [I dt I; 0 I], Q for white acceleration of density q.
void propagate(Vec6& x, Mat6& P, double dt, double q) {
  Mat6 F = Mat6::Identity();
  F.topRightCorner<3, 3>() = dt * Eigen::Matrix3d::Identity();
  Mat6 Q = Mat6::Zero();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  Q.topLeftCorner<3, 3>() = q * dt * dt * dt / 3.0 * I;
  Q.topRightCorner<3, 3>() = q * dt * dt / 2.0 * I;
  Q.bottomLeftCorner<3, 3>() = q * dt * dt / 2.0 * I;
  Q.bottomRightCorner<3, 3>() = q * dt * I;
  x = F * x;
  P = F * P * F.transpose() + Q;
}

/// The measurement of the first three states: returns the NIS; applies the update if accept(NIS).
template <class Accept>
double measure(Vec6& x, Mat6& P, const Eigen::Vector3d& innovation, const Eigen::Matrix3d& R, Accept accept) {
  const Eigen::Matrix3d S = P.topLeftCorner<3, 3>() + R;
  const Eigen::LDLT<Eigen::Matrix3d> Sinv(S);
  const double nis = innovation.dot(Sinv.solve(innovation));
  if (!accept(nis)) return nis;
  const Eigen::Matrix<double, 6, 3> K = Sinv.solve(P.topRows<3>()).transpose();  // P H^T S^-1, S symmetric
  x += K * innovation;
  Mat6 IKH = Mat6::Identity();
  IKH.leftCols<3>() -= K;
  P = IKH * P * IKH.transpose();
  P.noalias() += K * R * K.transpose();  // Joseph form: stays symmetric positive definite
  return nis;
}

bool finiteCovariance(const Eigen::Matrix3d& M) { return M.allFinite() && M.diagonal().minCoeff() > 0; }
}  // namespace

double TargetFilter::State::positionSigma() const {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(P_position.topLeftCorner<3, 3>());
  return std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff()));
}

TargetFilter::TargetFilter(const TargetFilterOptions& options) : options_(options) {
  for (double v : {options.acceleration_sigma_m_s2, options.angular_acceleration_sigma_rad_s2, options.initial_velocity_sigma_m_s,
                   options.initial_angular_velocity_sigma_rad_s, options.gate_chi2}) {
    if (!(v > 0) || !std::isfinite(v)) throw InputError("target filter: the noise densities, priors and gate must be positive and finite");
  }
  if (options.restart_after_refusals < 1) throw InputError("target filter: restart_after_refusals must be at least 1");
}

TargetFilter::State TargetFilter::predict(double t) const {
  State s = x_;
  if (!initialized_) return s;
  const double dt = t - x_.t;
  if (dt < 0) throw InputError("target filter: prediction to " + std::to_string(t) + " s, before the last measurement at " + std::to_string(x_.t) + " s");
  Vec6 xp;
  xp << s.rMo.t, s.v;
  propagate(xp, s.P_position, dt, options_.acceleration_sigma_m_s2 * options_.acceleration_sigma_m_s2);
  Vec6 xr;
  xr << Eigen::Vector3d::Zero(), s.w;
  propagate(xr, s.P_rotation, dt, options_.angular_acceleration_sigma_rad_s2 * options_.angular_acceleration_sigma_rad_s2);
  s.rMo.t = xp.head<3>();
  s.v = xp.tail<3>();
  s.rMo.q = (Quaternion::fromRotationVector(xr.head<3>()) * s.rMo.q).normalized();
  s.w = xr.tail<3>();
  s.t = t;
  return s;
}

bool TargetFilter::update(double t, const Pose& rMo, const PoseCovariance& R) {
  if (!std::isfinite(t) || !rMo.t.allFinite() || !rMo.q.allFinite() || !finiteCovariance(R.position) || !finiteCovariance(R.rotation)) {
    throw InputError("target filter: a measurement with a non-finite time, pose or covariance");
  }
  if (initialized_ && t < x_.t) {
    throw InputError("target filter: measurement at " + std::to_string(t) + " s is older than the last one (" + std::to_string(x_.t) + " s)");
  }
  const auto start = [&] {
    x_ = State();
    x_.t = t;
    x_.rMo = rMo;
    x_.P_position.topLeftCorner<3, 3>() = R.position;
    x_.P_position.bottomRightCorner<3, 3>() = std::pow(options_.initial_velocity_sigma_m_s, 2) * Eigen::Matrix3d::Identity();
    x_.P_rotation.topLeftCorner<3, 3>() = R.rotation;
    x_.P_rotation.bottomRightCorner<3, 3>() = std::pow(options_.initial_angular_velocity_sigma_rad_s, 2) * Eigen::Matrix3d::Identity();
    initialized_ = true;
    refusals_ = 0;
    last_nis_ = 0;
  };
  if (!initialized_) {
    start();
    return true;
  }
  State s = predict(t);
  Vec6 xp;
  xp << s.rMo.t, s.v;
  Vec6 xr;
  xr << Eigen::Vector3d::Zero(), s.w;
  const Eigen::Vector3d dp = rMo.t - s.rMo.t;
  const Eigen::Vector3d dr = (rMo.q * s.rMo.q.conjugate()).toRotationVector();  // left perturbation in {R}
  const auto gate = [&](double nis) { return nis <= options_.gate_chi2; };
  // Both blocks pass the gate or the measurement is refused as a whole (one pose, one outlier).
  Vec6 xp_try = xp, xr_try = xr;
  Mat6 Pp = s.P_position, Pr = s.P_rotation;
  const double nis_p = measure(xp_try, Pp, dp, R.position, gate);
  const double nis_r = measure(xr_try, Pr, dr, R.rotation, gate);
  if (!gate(nis_p) || !gate(nis_r)) {
    ++refused_total_;
    if (++refusals_ >= options_.restart_after_refusals) {
      start();  // the model no longer explains the measurements (a jump in the motion): begin again
      return true;
    }
    return false;
  }
  refusals_ = 0;
  last_nis_ = nis_p;
  x_ = s;
  x_.rMo.t = xp_try.head<3>();
  x_.v = xp_try.tail<3>();
  x_.rMo.q = (Quaternion::fromRotationVector(xr_try.head<3>()) * s.rMo.q).normalized();
  x_.w = xr_try.tail<3>();
  x_.P_position = Pp;
  x_.P_rotation = Pr;
  // The rotation state is re-centred on the new nominal orientation (its perturbation is now 0).
  return true;
}

}  // namespace asv
