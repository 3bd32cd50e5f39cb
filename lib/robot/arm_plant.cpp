// SPDX-License-Identifier: GPL-2.0-or-later
#include "robot/arm_plant.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "geometry/error.h"

namespace asv {
namespace {
/// A limit of 0 is none.
double orNone(double limit) {
  if (limit > 0.0) return limit;
  return std::numeric_limits<double>::infinity();
}
/// A value over its limit by more than rounding (1 ppm).
bool over(double value, double limit) { return std::abs(value) > limit * (1.0 + 1e-6); }
}  // namespace

const char* toString(LimitViolation::Kind kind) {
  switch (kind) {
    case LimitViolation::Kind::Velocity: return "velocity";
    case LimitViolation::Kind::Acceleration: return "acceleration";
    case LimitViolation::Kind::Jerk: return "jerk";
    case LimitViolation::Kind::Position: return "position";
  }
  return "?";
}

double JerkLimitedRamp::step(double target, double h, const JointLimits& limits) {
  const double V = limits.velocity_max, A = orNone(limits.acceleration_max), J = orNone(limits.jerk_max);
  const double e = std::clamp(target, -V, V) - v_;
  double a = 0.0;
  if (std::isinf(J)) {
    a = std::clamp(e / h, -A, A);
  } else {
    // In the frame where the target is ahead (e >= 0): the largest acceleration a for this tick
    // from which the jerk limit, lowering it by J h a tick, covers at most e. With n whole steps
    // down, the velocity covered is f(a) = a h (1 + n) - J h^2 n (n + 1) / 2 for a in
    // [n J h, (n + 1) J h): piecewise linear, so f(a) = e is solved exactly.
    const double sign = e < 0.0 ? -1.0 : 1.0, ahead = std::abs(e), now = sign * a_, step = J * h;
    const double n = std::floor(0.5 * (std::sqrt(1.0 + 8.0 * ahead / (step * h)) - 1.0));
    const double best = (ahead + step * h * n * (n + 1.0) / 2.0) / (h * (1.0 + n));
    a = sign * std::clamp(std::clamp(best, now - step, now + step), -A, A);
  }
  a_ = a;
  v_ += a * h;
  return v_;
}

ArmPlant::ArmPlant(const ScrewChain& robot, const Eigen::VectorXd& q0) : robot_(robot), q_(q0) {
  robot.checkJoints(q0, "initial joints");
  if (!robot.positionLimitViolations(q0).empty()) throw InputError("initial joints: outside the robot's position limits");
  const auto n = static_cast<Eigen::Index>(robot.dof());
  qdot_ = qddot_ = command_ = reference_ = last_ref_ = last_ref_acc_ = applied_ = applied_acc_ = peak_acc_ = peak_jerk_ = Eigen::VectorXd::Zero(n);
  shapers_.resize(robot.dof());
  clamps_.resize(robot.dof());
  for (std::vector<bool>& o : over_) o.assign(robot.dof(), false);
}

void ArmPlant::command(const Eigen::VectorXd& qdot) {
  robot_.checkJoints(qdot, "joint velocity command");
  if (!stopped_) command_ = qdot;
}

void ArmPlant::stop() { command_.setZero(); }

void ArmPlant::step(double dt) {
  if (!(dt > 0.0)) return;
  // Ticks of at most 1 ms, the last one shorter, so that the ticks sum to dt exactly. The
  // limits are judged on each tick's own length, as the shaper shapes on it.
  double left = dt;
  while (left > 1e-12) {
    const double h = std::min(kTick, left);
    tick(h);
    left -= h;
  }
}

void ArmPlant::tick(double h) {
  const double sent_at = t_;  // the tick's command is the one given before it
  t_ += h;
  const ArmPlantSettings& s = robot_.plant();
  // The controller's side: the command, shaped or not, leaves now and reaches the arm after the latency.
  Eigen::VectorXd sent = command_;
  for (std::size_t i = 0; shaping_ && i < robot_.dof(); ++i) {
    sent[static_cast<Eigen::Index>(i)] = shapers_[i].step(command_[static_cast<Eigen::Index>(i)], h, robot_.joints()[i].limits);
  }
  in_flight_.emplace_back(sent_at + s.command_latency_s, sent);
  // A command that arrives at time T moves the joints from the first tick that starts at T or later.
  while (!in_flight_.empty() && in_flight_.front().first <= sent_at + 1e-9) {
    reference_ = in_flight_.front().second;
    in_flight_.pop_front();
  }
  if (stopped_) reference_.setZero();
  for (std::size_t i = 0; i < robot_.dof(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    const double applied = judge(i, reference_[k], h);
    const VelocityLoop& loop = robot_.joints()[i].loop;
    if (loop.time_constant_s > 0.0) {
      qdot_[k] += (applied - qdot_[k]) * -std::expm1(-h / loop.time_constant_s);
    } else if (loop.bandwidth_hz > 0.0) {
      const double w = 2.0 * M_PI * loop.bandwidth_hz;
      qddot_[k] += h * (w * w * (applied - qdot_[k]) - 2.0 * loop.damping * w * qddot_[k]);
      qdot_[k] += h * qddot_[k];
    } else {
      qdot_[k] = applied;
    }
    const JointLimits& l = robot_.joints()[i].limits;
    const double next = q_[k] + qdot_[k] * h;
    const bool beyond = next > l.position_max || next < l.position_min;
    if (beyond && !over_[3][i]) violate(LimitViolation::Kind::Position, i, next, next > l.position_max ? l.position_max : l.position_min);
    over_[3][i] = beyond;
    q_[k] = std::clamp(next, l.position_min, l.position_max);
    if (beyond) qdot_[k] = qddot_[k] = 0.0;
  }
}

double ArmPlant::judge(std::size_t i, double v_ref, double h) {
  const auto k = static_cast<Eigen::Index>(i);
  const JointLimits& l = robot_.joints()[i].limits;
  const double a_ref = (v_ref - last_ref_[k]) / h;
  // The first tick's jerk is judged from rest (the arm starts still).
  const double j_ref = (a_ref - last_ref_acc_[k]) / h;
  last_ref_[k] = v_ref;
  last_ref_acc_[k] = a_ref;
  if (stopped_) {  // the stop after an abort: nothing more is judged
    applied_[k] = clamps_[i].step(0.0, h, l);
    applied_acc_[k] = clamps_[i].acceleration();
    return applied_[k];
  }
  const double A = orNone(l.acceleration_max), J = orNone(l.jerk_max);
  record_.max_velocity_ratio = std::max(record_.max_velocity_ratio, std::abs(v_ref) / l.velocity_max);
  if (std::isfinite(A)) peak_acc_[k] = std::max(peak_acc_[k], std::abs(a_ref) / A);
  if (std::isfinite(J)) peak_jerk_[k] = std::max(peak_jerk_[k], std::abs(j_ref) / J);
  record_.max_acceleration_ratio = std::max(record_.max_acceleration_ratio, peak_acc_[k]);
  record_.max_jerk_ratio = std::max(record_.max_jerk_ratio, peak_jerk_[k]);
  const bool breach[3] = {over(v_ref, l.velocity_max), over(a_ref, A), over(j_ref, J)};
  const double values[3] = {v_ref, a_ref, j_ref}, limits[3] = {l.velocity_max, A, J};
  for (int kind = 0; kind < 3; ++kind) {
    if (breach[kind] && !over_[kind][i]) violate(static_cast<LimitViolation::Kind>(kind), i, values[kind], limits[kind]);
    over_[kind][i] = breach[kind];
  }
  // The arm follows the reference while it can from where it is (within its limits); otherwise,
  // or once stopped, its own limiter takes it there.
  const double a_new = (v_ref - applied_[k]) / h;
  const bool feasible = !stopped_ && !over(v_ref, l.velocity_max) && !over(a_new, A) && !over((a_new - applied_acc_[k]) / h, J);
  if (feasible) {
    clamps_[i].set(v_ref, a_new);
  } else {
    clamps_[i].step(stopped_ ? 0.0 : v_ref, h, l);  // stopped_: this tick's breach aborted
  }
  applied_[k] = clamps_[i].velocity();
  applied_acc_[k] = clamps_[i].acceleration();
  return applied_[k];
}

void ArmPlant::violate(LimitViolation::Kind kind, std::size_t joint, double value, double limit) {
  LimitViolation v;
  v.kind = kind;
  v.joint = static_cast<int>(joint);
  v.time_s = t_;
  v.value = value;
  v.limit = limit;
  ++record_.counts[static_cast<int>(kind)];
  if (record_.violations.size() < PlantRecord::kMaxRecorded) record_.violations.push_back(v);
  if (robot_.plant().limits == LimitPolicy::Abort && !stopped_) abort(v);
}

void ArmPlant::abort(const LimitViolation& v) {
  stopped_ = true;
  command_.setZero();
  record_.aborted = true;
  std::ostringstream s;
  s.precision(4);
  const char* unit = v.kind == LimitViolation::Kind::Velocity ? "rad/s" : v.kind == LimitViolation::Kind::Acceleration ? "rad/s^2"
                     : v.kind == LimitViolation::Kind::Jerk ? "rad/s^3" : "rad";
  s << "the arm stopped (limits: abort) at t = " << v.time_s << " s: joint " << robot_.joints()[static_cast<std::size_t>(v.joint)].name << " "
    << toString(v.kind) << " " << std::abs(v.value) << " " << unit << " over its limit " << v.limit << " " << unit;
  record_.abort_reason = s.str();
}

void ArmPlant::takePeaks(Eigen::VectorXd& acceleration_ratio, Eigen::VectorXd& jerk_ratio) {
  acceleration_ratio = peak_acc_;
  jerk_ratio = peak_jerk_;
  peak_acc_.setZero();
  peak_jerk_.setZero();
}

Eigen::VectorXd ArmPlant::encoders() const {
  const double r = robot_.plant().encoder_resolution_rad;
  if (!(r > 0.0)) return q_;
  return (q_ / r).array().round().matrix() * r;
}

double ArmPlant::effectiveDelay() const {
  double lag = 0.0;
  for (const ScrewJoint& j : robot_.joints()) {
    if (j.loop.time_constant_s > 0.0) lag = std::max(lag, j.loop.time_constant_s);
    if (j.loop.bandwidth_hz > 0.0) lag = std::max(lag, 2.0 * j.loop.damping / (2.0 * M_PI * j.loop.bandwidth_hz));
  }
  return robot_.plant().command_latency_s + lag;
}

}  // namespace asv
