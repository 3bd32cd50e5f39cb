// SPDX-License-Identifier: GPL-2.0-or-later
#include "servo/motion_filter.h"

#include <Eigen/Dense>
#include <cmath>

#include "geometry/error.h"

namespace asv {
namespace {
using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;
using Block = MotionFilter::Block;
using ModelState = MotionFilter::ModelState;
constexpr std::size_t kCv = 0, kCa = 1;

/// Over dt: constant acceleration, or (ca false) constant velocity with the acceleration held at 0.
Mat9 transition(double dt, bool ca) {
  Mat9 F = Mat9::Identity();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  F.block<3, 3>(0, 3) = dt * I;
  if (ca) {
    F.block<3, 3>(0, 6) = 0.5 * dt * dt * I;
    F.block<3, 3>(3, 6) = dt * I;
  } else {
    F.block<3, 3>(6, 6).setZero();
  }
  return F;
}

/// White jerk of density q (ca), or white acceleration (cv), per axis over dt.
Mat9 processNoise(double dt, double q, bool ca) {
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  const double d2 = dt * dt, d3 = d2 * dt;
  if (ca) {
    c << d3 * d2 / 20, d2 * d2 / 8, d3 / 6, d2 * d2 / 8, d3 / 3, d2 / 2, d3 / 6, d2 / 2, dt;
  } else {
    c.topLeftCorner<2, 2>() << d3 / 3, d2 / 2, d2 / 2, dt;
  }
  Mat9 Q = Mat9::Zero();
  for (Eigen::Index i = 0; i < 3; ++i) {
    for (Eigen::Index j = 0; j < 3; ++j) Q.block<3, 3>(3 * i, 3 * j) = q * c(i, j) * Eigen::Matrix3d::Identity();
  }
  return Q;
}

void propagate(Block& b, double dt, double q, bool ca) {
  const Mat9 F = transition(dt, ca);
  b.x = F * b.x;
  b.P = F * b.P * F.transpose() + processNoise(dt, q, ca);
}

struct Innovation {
  Eigen::Vector3d nu;
  Eigen::Matrix3d S;
  double nis = 0, log_likelihood = 0;
};

Innovation innovate(const Block& b, const Eigen::Vector3d& nu, const Eigen::Matrix3d& R) {
  Innovation in;
  in.nu = nu;
  in.S = b.P.topLeftCorner<3, 3>() + R;
  const Eigen::LDLT<Eigen::Matrix3d> S(in.S);
  in.nis = nu.dot(S.solve(nu));
  in.log_likelihood = -0.5 * (in.nis + std::log(S.vectorD().prod()) + 3.0 * std::log(2.0 * M_PI));
  return in;
}

/// The Kalman update of the block's first three states by `in` (Joseph form).
void apply(Block& b, const Innovation& in, const Eigen::Matrix3d& R) {
  const Eigen::Matrix<double, 9, 3> K = in.S.ldlt().solve(b.P.topRows<3>()).transpose();
  b.x += K * in.nu;
  Mat9 IKH = Mat9::Identity();
  IKH.leftCols<3>() -= K;
  b.P = IKH * b.P * IKH.transpose();
  b.P.noalias() += K * R * K.transpose();
}

/// The rotation's perturbation folded into the nominal orientation (then zero).
void recentre(ModelState& s) {
  s.q = (Quaternion::fromRotationVector(s.rotation.x.head<3>()) * s.q).normalized();
  s.rotation.x.head<3>().setZero();
}

Eigen::Vector3d rotationFrom(const Quaternion& q, const Quaternion& reference) { return (q * reference.conjugate()).toRotationVector(); }

/// Weighted mean and spread of blocks expressed alike: sum w_i (P_i + (x_i - x)(x_i - x)^T).
Block mix(const std::array<Block, 2>& b, const std::array<double, 2>& w) {
  Block out;
  for (std::size_t i = 0; i < 2; ++i) out.x += w[i] * b[i].x;
  for (std::size_t i = 0; i < 2; ++i) {
    const Vec9 d = b[i].x - out.x;
    out.P += w[i] * (b[i].P + d * d.transpose());
  }
  return out;
}

/// The models' states mixed with weights w, the rotation in the tangent space at `reference`.
ModelState mixStates(const std::array<ModelState, 2>& m, const std::array<double, 2>& w, const Quaternion& reference) {
  ModelState out;
  out.position = mix({m[0].position, m[1].position}, w);
  std::array<Block, 2> r = {m[0].rotation, m[1].rotation};
  for (std::size_t i = 0; i < 2; ++i) r[i].x.head<3>() = rotationFrom(m[i].q, reference);
  out.rotation = mix(r, w);
  out.q = reference;
  recentre(out);
  return out;
}

}  // namespace

MotionModel parseMotionModel(const std::string& name) {
  if (name == "cv") return MotionModel::ConstantVelocity;
  if (name == "ca") return MotionModel::ConstantAcceleration;
  if (name == "imm") return MotionModel::Interacting;
  throw InputError("motion model '" + name + "': expected cv (constant velocity), ca (constant acceleration) or imm (both, interacting)");
}

const char* toString(MotionModel model) {
  switch (model) {
    case MotionModel::ConstantVelocity: return "cv";
    case MotionModel::ConstantAcceleration: return "ca";
    case MotionModel::Interacting: return "imm";
  }
  return "?";
}

MotionFilter::MotionFilter(const MotionFilterOptions& o) : options_(o) {
  for (double v : {o.jerk_sigma_m_s3, o.angular_jerk_sigma_rad_s3, o.initial_acceleration_sigma_m_s2, o.initial_angular_acceleration_sigma_rad_s2,
                   o.quiet_acceleration_sigma_m_s2, o.quiet_angular_acceleration_sigma_rad_s2}) {
    if (!(v > 0) || !std::isfinite(v)) throw InputError("motion filter: the jerk densities and acceleration priors must be positive and finite");
  }
  if (!(o.switch_probability > 0 && o.switch_probability <= 0.5)) {
    throw InputError("motion filter: switch_probability " + std::to_string(o.switch_probability) + " (expected in (0, 0.5])");
  }
  cv_.emplace(o.cv);  // checks the cv settings, which ca and imm share
  if (o.model != MotionModel::ConstantVelocity) cv_.reset();
}

bool MotionFilter::initialized() const { return cv_ ? cv_->initialized() : initialized_; }
double MotionFilter::time() const { return cv_ ? cv_->state().t : t_; }
double MotionFilter::lastNis() const { return cv_ ? cv_->lastNis() : last_nis_; }

double MotionFilter::accelerationProbability() const {
  if (options_.model == MotionModel::Interacting) return mu_[kCa];
  return options_.model == MotionModel::ConstantAcceleration ? 1.0 : 0.0;
}

void MotionFilter::start(double t, const Pose& pose, const PoseCovariance& R) {
  const auto prior = [](const Eigen::Matrix3d& R0, double sv, double sa, bool ca) {
    Block b;
    b.P.topLeftCorner<3, 3>() = R0;
    b.P.block<3, 3>(3, 3) = sv * sv * Eigen::Matrix3d::Identity();
    if (ca) b.P.block<3, 3>(6, 6) = sa * sa * Eigen::Matrix3d::Identity();
    return b;
  };
  const TargetFilterOptions& c = options_.cv;
  for (std::size_t k = 0; k < 2; ++k) {
    ModelState& s = m_[k];
    s.position = prior(R.position, c.initial_velocity_sigma_m_s, options_.initial_acceleration_sigma_m_s2, k == kCa);
    s.position.x.head<3>() = pose.t;
    s.rotation = prior(R.rotation, c.initial_angular_velocity_sigma_rad_s, options_.initial_angular_acceleration_sigma_rad_s2, k == kCa);
    s.q = pose.q;
  }
  mu_ = {0.5, 0.5};
  t_ = t;
  initialized_ = true;
  refusals_ = 0;
  last_nis_ = 0;
}

ModelState MotionFilter::advanced(ModelState s, std::size_t k, double dt) const {
  const bool ca = k == kCa;
  // (Model cv here is the imm's quiet one; the cv filter itself is TargetFilter.)
  const double qp = ca ? options_.jerk_sigma_m_s3 : options_.quiet_acceleration_sigma_m_s2;
  const double qr = ca ? options_.angular_jerk_sigma_rad_s3 : options_.quiet_angular_acceleration_sigma_rad_s2;
  propagate(s.position, dt, qp * qp, ca);
  propagate(s.rotation, dt, qr * qr, ca);
  recentre(s);
  return s;
}

Pose MotionFilter::predict(double t) const {
  if (cv_) return cv_->predict(t).rMo;
  if (!initialized_) return Pose();
  const double dt = t - t_;
  if (dt < 0) throw InputError("motion filter: prediction to " + std::to_string(t) + " s, before the last measurement at " + std::to_string(t_) + " s");
  if (options_.model == MotionModel::ConstantAcceleration) {
    const ModelState s = advanced(m_[kCa], kCa, dt);
    return Pose(s.q, s.position.x.head<3>());
  }
  const std::array<ModelState, 2> p = {advanced(m_[kCv], kCv, dt), advanced(m_[kCa], kCa, dt)};
  const ModelState s = mixStates(p, mu_, p[mu_[kCa] > mu_[kCv] ? kCa : kCv].q);
  return Pose(s.q, s.position.x.head<3>());
}

bool MotionFilter::refuse(double t, const Pose& pose, const PoseCovariance& R) {
  if (++refusals_ >= options_.cv.restart_after_refusals) {
    start(t, pose, R);  // the models no longer explain the measurements: begin again
    return true;
  }
  return false;
}

bool MotionFilter::update(double t, const Pose& pose, const PoseCovariance& R) {
  if (cv_) return cv_->update(t, pose, R);
  if (!std::isfinite(t) || !pose.t.allFinite() || !pose.q.allFinite() || !R.position.allFinite() || !R.rotation.allFinite() ||
      R.position.diagonal().minCoeff() <= 0 || R.rotation.diagonal().minCoeff() <= 0) {
    throw InputError("motion filter: a measurement with a non-finite time, pose or covariance");
  }
  if (initialized_ && t < t_) {
    throw InputError("motion filter: measurement at " + std::to_string(t) + " s is older than the last one (" + std::to_string(t_) + " s)");
  }
  if (!initialized_) {
    start(t, pose, R);
    return true;
  }
  return options_.model == MotionModel::ConstantAcceleration ? updateOne(t, pose, R) : updateInteracting(t, pose, R);
}

bool MotionFilter::updateOne(double t, const Pose& pose, const PoseCovariance& R) {
  ModelState s = advanced(m_[kCa], kCa, t - t_);
  const Innovation ip = innovate(s.position, pose.t - s.position.x.head<3>(), R.position);
  const Innovation ir = innovate(s.rotation, rotationFrom(pose.q, s.q), R.rotation);
  if (ip.nis > options_.cv.gate_chi2 || ir.nis > options_.cv.gate_chi2) return refuse(t, pose, R);
  apply(s.position, ip, R.position);
  apply(s.rotation, ir, R.rotation);
  recentre(s);
  m_[kCa] = s;
  t_ = t;
  refusals_ = 0;
  last_nis_ = ip.nis;
  return true;
}

bool MotionFilter::updateInteracting(double t, const Pose& pose, const PoseCovariance& R) {
  // Mixing: each model starts from the blend of both, weighted by the chance it was the other.
  const double p = options_.switch_probability;
  const double Pi[2][2] = {{1 - p, p}, {p, 1 - p}};  // Pi[i][j]: from model i to model j
  std::array<double, 2> c{};
  std::array<ModelState, 2> next;
  for (std::size_t j = 0; j < 2; ++j) {
    c[j] = Pi[0][j] * mu_[0] + Pi[1][j] * mu_[1];
    const std::array<double, 2> w = {Pi[0][j] * mu_[0] / c[j], Pi[1][j] * mu_[1] / c[j]};
    next[j] = advanced(mixStates(m_, w, m_[j].q), j, t - t_);
  }
  // Each model's innovation; the measurement passes if one model explains it.
  std::array<Innovation, 2> ip, ir;
  bool explained = false;
  for (std::size_t j = 0; j < 2; ++j) {
    ip[j] = innovate(next[j].position, pose.t - next[j].position.x.head<3>(), R.position);
    ir[j] = innovate(next[j].rotation, rotationFrom(pose.q, next[j].q), R.rotation);
    explained = explained || (ip[j].nis <= options_.cv.gate_chi2 && ir[j].nis <= options_.cv.gate_chi2);
  }
  if (!explained) return refuse(t, pose, R);
  // The mixture's position innovation and its covariance, for the NIS.
  const Eigen::Vector3d nu = c[0] * ip[0].nu + c[1] * ip[1].nu;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (std::size_t j = 0; j < 2; ++j) S += c[j] * (ip[j].S + (ip[j].nu - nu) * (ip[j].nu - nu).transpose());
  last_nis_ = nu.dot(S.ldlt().solve(nu));
  // The models updated; their probabilities from their likelihoods (in logs: the likelihoods underflow).
  std::array<double, 2> log_w{};
  for (std::size_t j = 0; j < 2; ++j) {
    apply(next[j].position, ip[j], R.position);
    apply(next[j].rotation, ir[j], R.rotation);
    recentre(next[j]);
    log_w[j] = std::log(c[j]) + ip[j].log_likelihood + ir[j].log_likelihood;
  }
  const double top = std::max(log_w[0], log_w[1]);
  const double w0 = std::exp(log_w[0] - top), w1 = std::exp(log_w[1] - top);
  // Neither model is ever ruled out for good: it must be able to take over when the motion changes.
  mu_ = {std::clamp(w0 / (w0 + w1), 1e-6, 1 - 1e-6), 0.0};
  mu_[1] = 1 - mu_[0];
  m_ = next;
  t_ = t;
  refusals_ = 0;
  return true;
}

}  // namespace asv
