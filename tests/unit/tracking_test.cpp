// SPDX-License-Identifier: GPL-2.0-or-later
// Tracking a moving target (docs/tracking.md): the motion model, the filter, the scenario schema
// and the closed loop against trajectories of the tests' own (other directions, speeds up to
// 0.15 m/s, rotation about other axes), PBVS and mono in the same runs.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <algorithm>
#include <random>
#include <sstream>
#include <unistd.h>

#include "geometry/error.h"
#include "sim/comparison.h"
#include "geometry/units.h"
#include "sim/rig_calibration.h"
#include "sim/simulation.h"
#include "servo/footage_tracker.h"
#include "servo/motion_filter.h"
#include "servo/target_filter.h"
#include "sim/target_motion.h"
#include "support/test_util.h"

using namespace asv;

namespace {

const Scenario& calibratedDefault() {
  static const Scenario sc = loadCalibratedScenario(test::sourcePath("config/scenario/default.yaml"));
  return sc;
}

/// The default scenario with the tag moving from 3 s on (the arm has servoed onto it by then).
Scenario moving(const TargetMotion& m, double duration_s, ControllerKind controller = ControllerKind::Tracking) {
  Scenario sc = calibratedDefault();
  sc.target_motion = m;
  sc.duration_s = duration_s;
  sc.timing = movingTargetTiming();
  sc.motion_blur = true;
  sc.controller = controller;
  checkReach(sc);
  return sc;
}

TargetMotion linear(const Eigen::Vector3d& v, const Eigen::Vector3d& w_deg_s = Eigen::Vector3d::Zero()) {
  TargetMotion m;
  m.type = TargetMotion::Type::Linear;
  m.start_s = 3.0;
  m.velocity_m_s = v;
  m.angular_velocity_rad_s = w_deg_s * kRadPerDeg;
  return m;
}

/// default.yaml with its relative paths made absolute and `extra` appended, in a temporary file.
std::string variant(const std::string& extra) {
  std::ifstream in(test::sourcePath("config/scenario/default.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string body = text.str();
  const std::string config = test::sourcePath("config/");
  for (std::size_t at = body.find("../"); at != std::string::npos; at = body.find("../", at)) body.replace(at, 3, config);
  static int n = 0;
  const std::string file = "/tmp/asv_tracking_test_" + std::to_string(getpid()) + "_" + std::to_string(n++) + ".yaml";
  std::ofstream(file) << body << extra;
  return file;
}

std::string loadError(const std::string& extra) {
  const std::string file = variant(extra);
  try {
    loadScenario(file);
  } catch (const InputError& e) {
    std::remove(file.c_str());
    return e.what();
  }
  std::remove(file.c_str());
  return "";
}

}  // namespace

TEST(TargetMotion, TwistIsTheDerivativeOfThePath) {
  const Pose rMo0(Quaternion::fromAxisAngle(Eigen::Vector3d(1, -2, 0.5), 0.7), Eigen::Vector3d(0.2, 0.3, -0.6));
  TargetMotion lin = linear(Eigen::Vector3d(0.05, -0.1, 0.02), Eigen::Vector3d(3, -7, 10));
  TargetMotion circ;
  circ.type = TargetMotion::Type::Circle;
  circ.start_s = 1.0;
  circ.radius_m = 0.12;
  circ.period_s = 5.0;
  for (const TargetMotion& m : {lin, circ}) {
    EXPECT_LT(distance(m.at(rMo0, 0.5), rMo0).translation_m, 1e-15);  // still before start_s
    for (double t : {3.2, 4.7, 6.1}) {
      const double h = 1e-5;
      const Pose a = m.at(rMo0, t - h), b = m.at(rMo0, t + h);
      const TargetMotion::Twist tw = m.twist(rMo0, t);
      EXPECT_LT(((b.t - a.t) / (2 * h) - tw.v).norm(), 1e-7) << toString(m.type) << " t=" << t;
      const Eigen::Vector3d w = (b.q * a.q.conjugate()).toRotationVector() / (2 * h);  // axes of {R}
      EXPECT_LT((w - tw.w).norm(), 1e-7) << toString(m.type) << " t=" << t;
    }
  }
  // The circle: its centre is the start minus [r, 0, 0], the radius stays r, the orientation fixed.
  for (double t : {1.3, 2.9, 5.5}) {
    const Pose p = circ.at(rMo0, t);
    EXPECT_NEAR((p.t - (rMo0.t - Eigen::Vector3d(0.12, 0, 0))).norm(), 0.12, 1e-12);
    EXPECT_NEAR(p.t.z(), rMo0.t.z(), 1e-15);
    EXPECT_LT(angularDistance(p.q, rMo0.q), 1e-15);
  }
  EXPECT_NEAR(circ.speed(), 2 * M_PI * 0.12 / 5.0, 1e-15);
  EXPECT_LT(distance(circ.at(rMo0, 1.0 + 5.0), rMo0).translation_m, 1e-12);  // one period: back at the start
}

TEST(TargetFilter, EstimatesTheTwistWithinItsOwnCovariance) {
  // The truth follows the filter's own model: a velocity and an angular velocity that random-walk
  // with the process noise's density. Then the errors lie within the filter's covariance and the
  // normalised innovation squared averages 3 (3 degrees of freedom).
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0, 1);
  const TargetFilterOptions o;
  const double dt = 1.0 / 30, sp = 0.5e-3, sr = 0.2 * kRadPerDeg;
  Eigen::Vector3d v(0.08, -0.05, 0.03), w(0.1, 0.0, -0.2);
  Pose truth(Quaternion::fromAxisAngle(Eigen::Vector3d(0, 1, 1), 0.4), Eigen::Vector3d(0.3, 0.1, -0.5));
  TargetFilter f(o);
  PoseCovariance R;
  R.position = sp * sp * Eigen::Matrix3d::Identity();
  R.rotation = sr * sr * Eigen::Matrix3d::Identity();
  double nis_sum = 0;
  int nis_n = 0, v_inside = 0, w_inside = 0, checked = 0;
  const auto randn = [&] { return Eigen::Vector3d(n(rng), n(rng), n(rng)); };
  constexpr int kSub = 20;  // the truth integrated finer than the measurements
  for (int k = 0; k < 600; ++k) {
    const double t = k * dt;
    if (k > 0) {
      for (int i = 0; i < kSub; ++i) {
        const double h = dt / kSub;
        v += o.acceleration_sigma_m_s2 * std::sqrt(h) * randn();
        w += o.angular_acceleration_sigma_rad_s2 * std::sqrt(h) * randn();
        truth.t += v * h;
        truth.q = (Quaternion::fromRotationVector(w * h) * truth.q).normalized();
      }
    }
    Pose z = truth;
    z.t += sp * randn();
    z.q = (Quaternion::fromRotationVector(sr * randn()) * z.q).normalized();
    if (!f.update(t, z, R)) continue;  // the 0.999 gate refuses about 1 in 500 (two blocks)
    if (k < 60) continue;  // the prior's transient
    nis_sum += f.lastNis();
    ++nis_n;
    const TargetFilter::State& s = f.state();
    const Eigen::Vector3d ev = s.v - v, ew = s.w - w;
    const Eigen::Matrix3d Pv = s.P_position.bottomRightCorner<3, 3>(), Pw = s.P_rotation.bottomRightCorner<3, 3>();
    ++checked;
    v_inside += ev.dot(Pv.ldlt().solve(ev)) <= 11.34;  // chi-square, 3 dof, 0.99
    w_inside += ew.dot(Pw.ldlt().solve(ew)) <= 11.34;
  }
  EXPECT_LE(f.refused(), 6);
  EXPECT_GT(nis_sum / nis_n, 2.6);
  EXPECT_LT(nis_sum / nis_n, 3.4);
  EXPECT_GT(v_inside, 0.97 * checked);
  EXPECT_GT(w_inside, 0.97 * checked);
  const TargetFilter::State s = f.state();
  // The prediction: 0.5 s ahead along the estimated twist, its uncertainty grows.
  const TargetFilter::State p = f.predict(s.t + 0.5);
  EXPECT_LT((p.rMo.t - (s.rMo.t + 0.5 * s.v)).norm(), 1e-12);
  EXPECT_GT(p.positionSigma(), 2 * s.positionSigma());
  // An outlier 50 mm off is refused; the state does not move.
  Pose outlier = p.rMo;
  outlier.t.x() += 0.05;
  const Eigen::Vector3d before = f.state().rMo.t;
  const int refused = f.refused();
  EXPECT_FALSE(f.update(s.t + 1.0 / 30, outlier, R));
  EXPECT_EQ(f.state().rMo.t, before);
  EXPECT_EQ(f.refused(), refused + 1);
  // Bad input is refused loudly.
  EXPECT_THROW(f.update(s.t - 1.0, s.rMo, R), InputError);
  Pose nan = s.rMo;
  nan.t.x() = NAN;
  EXPECT_THROW(f.update(s.t + 1.0, nan, R), InputError);
  PoseCovariance bad = R;
  bad.position(0, 0) = 0;
  EXPECT_THROW(f.update(s.t + 1.0, s.rMo, bad), InputError);
}

/// The scenario file's target_motion from YAML text (through the scenario's own reader).
TargetMotion motionFrom(const std::string& yaml) { return loadScenario(variant("target_motion: " + yaml + "\nduration_s: 6\n")).target_motion; }

TEST(TargetMotion, TheManoeuvringTypesAreTheirClosedFormsAndTheirTwistsTheDerivatives) {
  const Pose rMo0(Quaternion::fromAxisAngle(Eigen::Vector3d(0.3, -1, 0.2), 0.4), Eigen::Vector3d(0.2, 0.21, -0.66));
  // The figure-8, and a turning tag (angular velocity) on each type.
  const TargetMotion eight = motionFrom("{type: sine, start_s: 3.0, amplitude_m: [0.06, 0.015, 0], frequency_hz: [0.8, 1.6, 0], phase_deg: [0, 0, 0]}");
  const TargetMotion pieces = motionFrom(
      "{type: piecewise, start_s: 3.0, velocity_m_s: [0.05, 0, 0], angular_velocity_deg_s: [0, 0, 4], segments: ["
      "{duration_s: 1.0, acceleration_m_s2: [0.2, 0, 0]}, {duration_s: 0.5, turn_rate_deg_s: 40}]}");
  const TargetMotion stop = motionFrom("{type: stop_and_go, start_s: 3.0, direction: [1, 1, 0], speed_m_s: 0.2, acceleration_m_s2: 2.0, move_s: 1.0, stop_s: 0.5}");
  const TargetMotion wander = motionFrom("{type: random, start_s: 3.0, seed: 7, max_speed_m_s: 0.2, max_acceleration_m_s2: 1.0, bandwidth_hz: 0.5}");
  for (const TargetMotion* m : {&eight, &pieces, &stop, &wander}) {
    EXPECT_TRUE(m->moves());
    EXPECT_LT(distance(m->at(rMo0, 2.0), rMo0).translation_m, 1e-15) << toString(m->type);  // still before start_s
    for (double t : {3.3, 4.2, 4.6, 5.1, 7.9}) {
      const double h = 1e-6;
      const Pose a = m->at(rMo0, t - h), b = m->at(rMo0, t + h);
      const TargetMotion::Twist tw = m->twist(rMo0, t);
      EXPECT_LT(((b.t - a.t) / (2 * h) - tw.v).norm(), 1e-6) << toString(m->type) << " t=" << t;
      EXPECT_LT(((b.q * a.q.conjugate()).toRotationVector() / (2 * h) - tw.w).norm(), 1e-6) << toString(m->type) << " t=" << t;
    }
  }
  // Figure-8: x = A sin(w t), y = B sin(2 w t) from the start, a peak speed of |(A w, B 2w)|.
  for (double tau : {0.1, 0.37, 1.2}) {
    const Eigen::Vector3d d = eight.at(rMo0, 3.0 + tau).t - rMo0.t;
    EXPECT_NEAR(d.x(), 0.06 * std::sin(2 * M_PI * 0.8 * tau), 1e-15);
    EXPECT_NEAR(d.y(), 0.015 * std::sin(2 * M_PI * 1.6 * tau), 1e-15);
    EXPECT_EQ(d.z(), 0.0);
  }
  EXPECT_NEAR(eight.speed(), std::hypot(0.06 * 2 * M_PI * 0.8, 0.015 * 2 * M_PI * 1.6), 1e-4);
  // Piecewise: 1 s at 0.2 m/s^2 from 0.05 m/s (x = 0.05 + 0.1 = 0.15 m, v = 0.25 m/s), then a
  // 40 deg/s turn for 0.5 s at that speed (an arc of radius v / w), then straight on.
  const Eigen::Vector3d d1 = pieces.at(rMo0, 4.0).t - rMo0.t;
  EXPECT_NEAR(d1.x(), 0.15, 1e-12);
  const double w = 40 * kRadPerDeg, r = 0.25 / w;
  const Eigen::Vector3d d2 = pieces.at(rMo0, 4.5).t - rMo0.t;
  EXPECT_NEAR(d2.x(), 0.15 + r * std::sin(w * 0.5), 1e-12);
  EXPECT_NEAR(d2.y(), r * (1 - std::cos(w * 0.5)), 1e-12);
  EXPECT_NEAR(pieces.twist(rMo0, 6.0).v.norm(), 0.25, 1e-12);
  EXPECT_NEAR(std::atan2(pieces.twist(rMo0, 6.0).v.y(), pieces.twist(rMo0, 6.0).v.x()), w * 0.5, 1e-12);
  // Stop-and-go: each 1.5 s cycle covers 0.2 (1.0 - 0.1) = 0.18 m along (1, 1, 0) / sqrt 2, still for 0.5 s.
  const Eigen::Vector3d dir = Eigen::Vector3d(1, 1, 0).normalized();
  for (int cycle = 1; cycle <= 3; ++cycle) {
    EXPECT_NEAR((stop.at(rMo0, 3.0 + 1.5 * cycle).t - rMo0.t - 0.18 * cycle * dir).norm(), 0.0, 1e-12);
    EXPECT_EQ(stop.twist(rMo0, 3.0 + 1.5 * cycle - 0.2).v.norm(), 0.0);
  }
  EXPECT_NEAR(stop.twist(rMo0, 3.05).v.norm(), 0.1, 1e-12);  // accelerating at 2 m/s^2
  EXPECT_NEAR(stop.speed(), 0.2, 1e-12);
  // Random: within its speed and acceleration over a long run, and the same path for the same seed.
  double top_v = 0, top_a = 0;
  EXPECT_LT(wander.twist(rMo0, 3.0).v.norm(), 1e-15);  // it starts from rest
  for (double t = 3.0 + 1e-3; t < 103.0; t += 0.01) {
    const double h = 1e-4;
    top_v = std::max(top_v, wander.twist(rMo0, t).v.norm());
    top_a = std::max(top_a, ((wander.twist(rMo0, t + h).v - wander.twist(rMo0, t - h).v) / (2 * h)).norm());
  }
  EXPECT_LE(top_v, 0.2 + 1e-12);
  EXPECT_LE(top_a, 1.0 + 1e-6);
  EXPECT_GT(top_v, 0.05);  // it does move at a speed of its bound's order
  const TargetMotion again = motionFrom("{type: random, start_s: 3.0, seed: 7, max_speed_m_s: 0.2, max_acceleration_m_s2: 1.0, bandwidth_hz: 0.5}");
  const TargetMotion other = motionFrom("{type: random, start_s: 3.0, seed: 8, max_speed_m_s: 0.2, max_acceleration_m_s2: 1.0, bandwidth_hz: 0.5}");
  EXPECT_EQ(again.at(rMo0, 9.0).t, wander.at(rMo0, 9.0).t);
  EXPECT_GT((other.at(rMo0, 9.0).t - wander.at(rMo0, 9.0).t).norm(), 1e-3);
  EXPECT_EQ(wander.at(rMo0, 9.0).t.z(), rMo0.t.z());  // axes [1, 1, 0] by default: in {R}'s x-y plane
}

TEST(TrackingScenario, BadTargetMotionIsAClearError) {
  const auto expectError = [](const std::string& extra, const std::string& needle) {
    const std::string what = loadError(extra);
    EXPECT_NE(what.find(needle), std::string::npos) << "for:\n" << extra << "\ngot: " << what;
  };
  expectError("target_motion: {type: linear, velocity_m_s: [0.1, 0, 0], sped: 3}\nduration_s: 5\n", "unknown key 'sped'");
  expectError("target_motion: {type: spiral}\nduration_s: 5\n", "static, linear, circle, sine, piecewise, stop_and_go or random");
  // The manoeuvring types, key by key.
  expectError("target_motion: {type: sine, amplitude_m: [0.06, 0, 0], frequency_hz: [0.8, 0, 0], velocity_m_s: [1, 0, 0]}\nduration_s: 5\n",
              "it belongs to type linear");
  expectError("target_motion: {type: sine, amplitude_m: [0.06, 0, 0], frequency_hz: [-1, 0, 0]}\nduration_s: 5\n", "target_motion.frequency_hz");
  expectError("target_motion: {type: sine, amplitude_m: [0, 0, 0], frequency_hz: [1, 0, 0]}\nduration_s: 5\n", "target_motion.amplitude_m");
  expectError("target_motion: {type: piecewise, segments: []}\nduration_s: 5\n", "target_motion.segments");
  expectError("target_motion: {type: piecewise, segments: [{duration_s: 1, acceleration_m_s2: [1, 0, 0], turn_rate_deg_s: 5}]}\nduration_s: 5\n",
              "target_motion.segments[0]");
  expectError("target_motion: {type: piecewise, segments: [{duration_s: 1, acceleration: [1, 0, 0]}]}\nduration_s: 5\n", "unknown key 'acceleration'");
  expectError("target_motion: {type: stop_and_go, direction: [1, 0, 0], speed_m_s: 0.2, acceleration_m_s2: 2, move_s: 0.1}\nduration_s: 5\n",
              "target_motion.move_s");
  expectError("target_motion: {type: stop_and_go, direction: [0, 0, 0], speed_m_s: 0.2, acceleration_m_s2: 2, move_s: 1}\nduration_s: 5\n",
              "target_motion.direction");
  expectError("target_motion: {type: random, seed: 7, max_speed_m_s: 0.2, max_acceleration_m_s2: 1}\nduration_s: 5\n", "target_motion.bandwidth_hz");
  expectError("target_motion: {type: random, seed: 7, max_speed_m_s: 0.2, max_acceleration_m_s2: 1, bandwidth_hz: 0.5, axes: [0, 0, 0]}\nduration_s: 5\n",
              "target_motion.axes");
  expectError("target_motion: {angular_velocity_deg_s: [0, 0, 5]}\nduration_s: 5\n", "static target");
  expectError("target_motion: {type: circle, radius_m: 0.1, period_s: -8}\nduration_s: 5\n", "target_motion.period_s");
  expectError("target_motion: {type: circle, radius_m: -0.1, period_s: 8}\nduration_s: 5\n", "target_motion.radius_m");
  expectError("target_motion: {type: linear, velocity_m_s: [.nan, 0, 0]}\nduration_s: 5\n", "target_motion.velocity_m_s");
  expectError("target_motion: {type: linear, velocity_m_s: [0.1, 0, 0], radius_m: 0.1}\nduration_s: 5\n", "target_motion.radius_m");
  expectError("target_motion: {type: linear, velocity_m_s: [0.1, 0, 0]}\n", "duration_s");
  expectError("target_motion: {type: linear, velocity_m_s: [0.1, 0, 0]}\nduration_s: 5\ntiming: {exposure_ms: 40}\n", "timing.exposure_ms");
  expectError("target_motion: {type: linear, velocity_m_s: [0.1, 0, 0]}\nduration_s: 5\ntracking: {feedforward: maybe}\n", "tracking.feedforward");
  expectError("target_mution: {type: linear}\n", "unknown key 'target_mution'");
  // Out of reach: 0.5 m/s along x for 8 s is 4 m; the error names the time it becomes unreachable.
  const std::string far = loadError("target_motion: {type: linear, start_s: 0, velocity_m_s: [0.5, 0, 0]}\nduration_s: 8\n");
  EXPECT_NE(far.find("out of the arm's reach"), std::string::npos) << far;
  const std::size_t at = far.find("t = ");
  ASSERT_NE(at, std::string::npos) << far;
  const double t_bad = std::stod(far.substr(at + 4));
  EXPECT_GT(t_bad, 0.0);
  EXPECT_LT(t_bad, 8.0);
  // And the time is right: just before it the pose is reachable, at it not (checked by shortening the run).
  EXPECT_EQ(loadError("target_motion: {type: linear, start_s: 0, velocity_m_s: [0.5, 0, 0]}\nduration_s: " + std::to_string(t_bad - 0.1) + "\n"), "");
  // A valid moving file loads, with the moving-target clock.
  const std::string ok_file = variant("target_motion: {type: circle, start_s: 1, radius_m: 0.05, period_s: 6}\nduration_s: 4\n");
  const Scenario sc = loadScenario(ok_file);
  std::remove(ok_file.c_str());
  EXPECT_TRUE(sc.moving());
  EXPECT_EQ(sc.timing.control_rate_hz, 1000);
  EXPECT_EQ(sc.frames(), 120);
}

TEST(Tracking, OwnTrajectoriesAreFollowedAndPbvsLags) {
  struct Case {
    const char* name;
    TargetMotion motion;
  };
  TargetMotion circ;
  circ.type = TargetMotion::Type::Circle;
  circ.start_s = 3.0;
  circ.radius_m = 0.06;
  circ.period_s = 5.0;
  const Case cases[] = {
      {"0.15 m/s along +y", linear(Eigen::Vector3d(0, 0.15, 0))},
      {"0.14 m/s along +x+y", linear(Eigen::Vector3d(0.1, 0.1, 0))},
      {"0.12 m/s up and sideways, turning about x", linear(Eigen::Vector3d(0.06, 0.05, 0.09), Eigen::Vector3d(6, 0, 0))},
      {"turning about y and z", linear(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 5, -8))},
      {"a circle of 60 mm in 5 s", circ},
  };
  for (const Case& c : cases) {
    const Scenario sc = moving(c.motion, 6.5);
    const SimulationResult r = runSimulation(sc);
    ASSERT_TRUE(r.moving) << c.name;
    const TrackingFigures& f = r.tracking;
    EXPECT_TRUE(f.tracked) << c.name;
    EXPECT_EQ(f.lost_steps, 0) << c.name;
    EXPECT_GT(f.frames, 40) << c.name;
    EXPECT_LE(f.rms_translation_mm, 3.0) << c.name;
    EXPECT_LE(f.rms_rotation_deg, 0.3) << c.name;
    EXPECT_LE(f.velocity_rms_error_m_s, 0.01) << c.name;
    // The frames' clock: capture at mid-exposure, the pose 15 ms after the exposure, the command 1 ms after.
    const StepLog& l = r.log[100];
    EXPECT_NEAR(l.capture_s - l.time_s, 2e-3, 1e-12);
    EXPECT_NEAR(l.available_s - l.time_s, 19e-3, 1e-12);
    EXPECT_GE(l.command_s, l.available_s + 1e-3 - 1e-12);
    EXPECT_LE(l.command_s, l.available_s + 2e-3 + 1e-12);
    for (const StepLog& s : r.log) {
      for (Eigen::Index j = 0; j < s.qdot.size(); ++j) {
        ASSERT_LE(std::abs(s.qdot[j]), sc.robot.joints()[static_cast<std::size_t>(j)].limits.velocity_max * (1 + 1e-12)) << c.name;
      }
      ASSERT_TRUE(sc.robot.positionLimitViolations(s.q).empty()) << c.name;
    }
  }
  // Plain PBVS on the fastest one: the lag of a proportional law, at least 10x the tracking error.
  const SimulationResult t = runSimulation(moving(cases[0].motion, 6.5));
  const SimulationResult p = runSimulation(moving(cases[0].motion, 6.5, ControllerKind::Pbvs));
  EXPECT_GE(p.tracking.rms_translation_mm, 10.0 * t.tracking.rms_translation_mm);
  EXPECT_FALSE(p.tracking.tracked);  // never inside the 5 mm tolerance
}

TEST(Tracking, OcclusionOfAMovingTargetIsBridgedByThePrediction) {
  Scenario sc = moving(linear(Eigen::Vector3d(0.1, 0.0, 0.0)), 7.0);
  sc.occlusion_start = 150;  // 5.0 s .. 5.5 s
  sc.occlusion_end = 165;
  const SimulationResult r = runSimulation(sc);
  const TrackingFigures& f = r.tracking;
  // Judged on the TRUE error, a 0.5 s occlusion in a 2 s window is not "tracked": the faded
  // prediction falls behind (0.63 of the frames inside 5 mm). What the prediction buys is a bounded
  // error: an arm that stopped at the occlusion would be 0.1 m/s x 0.5 s = 50 mm behind at its end.
  EXPECT_FALSE(f.tracked);
  EXPECT_GT(f.tracked_fraction, 0.5);
  EXPECT_LT(f.tracked_fraction, TrackingFigures::kTrackedFraction);
  EXPECT_LT(f.max_translation_mm, 0.6 * 50.0);
  EXPECT_LE(f.reacquired_after_frames, 3.0);
  EXPECT_LE(f.back_in_tolerance_after_s, 1.0);
  double previous_speed = INFINITY;
  for (int k = 150; k < 165; ++k) {
    const StepLog& l = r.log[static_cast<std::size_t>(k)];
    EXPECT_EQ(l.cameras_used, 0);
    EXPECT_EQ(l.state, ServoState::Predicting) << k;
    const double speed = l.v_c.head<3>().norm();
    EXPECT_LE(speed, sc.tracking.max_speed_unseen_m_s + 1e-12);
    EXPECT_GT(speed, 0.01) << k;  // it keeps following
    if (k > 152) {
      EXPECT_LT(speed, previous_speed + 1e-3) << k;  // decaying (up to the feedback's small share)
    }
    previous_speed = speed;
  }
  // A long occlusion: the prediction's uncertainty outgrows the limit and it stops, as PBVS does.
  Scenario blind = sc;
  blind.occlusion_end = 240;
  const SimulationResult b = runSimulation(blind);
  EXPECT_EQ(b.log.back().state, ServoState::TargetLost);
  EXPECT_EQ(b.log.back().qdot.norm(), 0.0);
  EXPECT_FALSE(b.tracking.tracked);
  int predicting = 0;
  for (const StepLog& l : b.log) predicting += l.state == ServoState::Predicting;
  EXPECT_GT(predicting, 10);
  EXPECT_LT(predicting, 60);
}

TEST(SimCompare, ConfigurationsAreMeansAndWorstsOfTheirFiniteRuns) {
  // Two tracking-stereo runs (RMS 1 and 3 mm, one without a settling time), one tracking-mono and
  // one PBVS-stereo run: means and worsts per configuration, NaN left out, in the runs' order.
  const auto run = [](ControllerKind k, CameraMode m, double rms_mm, double depth_mm, double settle_s) {
    ComparisonRun r;
    r.controller = k;
    r.cameras = m;
    r.moving.tracking.rms_translation_mm = rms_mm;
    r.moving.tracking.estimate_rms_depth_mm = depth_mm;
    r.moving.tracking.tracked = rms_mm < 2;
    r.static_settling_s = settle_s;
    r.both_cameras_fraction = m == CameraMode::Stereo ? 0.8 : 0.0;
    return r;
  };
  ComparisonResult res;
  res.runs = {run(ControllerKind::Tracking, CameraMode::Stereo, 1.0, 0.05, 3.0), run(ControllerKind::Tracking, CameraMode::Mono, 1.2, 0.2, 3.5),
              run(ControllerKind::Tracking, CameraMode::Stereo, 3.0, 0.07, NAN), run(ControllerKind::Pbvs, CameraMode::Stereo, 40.0, 0.06, 3.1)};
  res.crb_depth_stereo_mm_per_px = 1.0;
  res.crb_depth_mono_mm_per_px = 2.5;
  const ComparisonSummary s = summarizeComparison(res, false);
  ASSERT_EQ(s.configurations.size(), 3u);
  EXPECT_EQ(s.configurations[0].label, "tracking stereo");
  EXPECT_EQ(s.configurations[1].label, "tracking mono");
  EXPECT_EQ(s.configurations[2].label, "pbvs stereo");
  const ConfigurationSummary& ts = s.configurations[0];
  EXPECT_EQ(ts.runs, 2);
  EXPECT_EQ(ts.tracked, 1);
  EXPECT_DOUBLE_EQ(ts.rms_translation_mm, 2.0);
  EXPECT_DOUBLE_EQ(ts.worst_rms_translation_mm, 3.0);
  EXPECT_DOUBLE_EQ(ts.static_settling_s, 3.0);  // the NaN left out
  EXPECT_DOUBLE_EQ(s.pbvs_over_tracking_rms, 20.0);
  EXPECT_DOUBLE_EQ(s.depth_ratio_measured, 0.06 / 0.2);
  EXPECT_DOUBLE_EQ(s.depth_ratio_bound, 0.4);
  EXPECT_EQ(configurationLabel(res.runs[0], true), "tracking stereo gaze");
}

TEST(TrackingScenario, ADurationGivenByTheCallerIsTheOneCheckedForReach) {
  // The conveyor carries the tag out of the arm's reach given time: a run of 1000 s is refused by
  // name, one of 2 s is the caller's, whatever the file says; a duration <= 0 (other than 0, the
  // file's) or NaN is refused.
  const std::string file = test::sourcePath("config/scenario/conveyor.yaml");
  EXPECT_DOUBLE_EQ(loadScenario(file, 2.0).duration_s, 2.0);
  EXPECT_GT(loadScenario(file).duration_s, 2.0);
  try {
    loadScenario(file, 1000.0);
    ADD_FAILURE() << "a 1000 s conveyor run was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("out of the arm's reach"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadScenario(file, -1.0), InputError);
  EXPECT_THROW(loadScenario(file, NAN), InputError);
}

TEST(Tracking, APoseTheGateRefusesIsNoSighting) {
  // A steady target, then one pose 0.3 m off (the filter's gate refuses it): that frame leaves the
  // target unseen, as a frame without it would; the next good pose is a sighting again.
  const Scenario& sc = calibratedDefault();
  TrackingController tc = sc.makeTrackingController();
  const Pose c1Mo(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitX(), M_PI), Eigen::Vector3d(0.01, -0.07, 0.35));
  TargetEstimate good;
  good.c1Mo = c1Mo;
  good.cameras = 2;
  double t = 0;
  for (int i = 0; i < 10; ++i, t += 1.0 / 30) tc.measurement(t, sc.q0, good);
  EXPECT_TRUE(tc.seen());
  TargetEstimate wild = good;
  wild.c1Mo = Pose(c1Mo.q, c1Mo.t + Eigen::Vector3d(0.3, 0, 0));
  const int refused_before = tc.filter().refused();
  tc.measurement(t, sc.q0, wild);
  t += 1.0 / 30;
  EXPECT_EQ(tc.filter().refused(), refused_before + 1);
  EXPECT_FALSE(tc.seen());
  tc.measurement(t, sc.q0, good);
  EXPECT_TRUE(tc.seen());
}

TEST(Tracking, StaticTargetConvergesAsBefore) {
  Scenario sc = calibratedDefault();
  sc.controller = ControllerKind::Tracking;
  const SimulationResult r = runSimulation(sc);
  ASSERT_TRUE(r.converged);
  EXPECT_FALSE(r.moving);
  EXPECT_LE(r.iterations, 150);
  EXPECT_LE(r.log.back().true_translation_mm, 1.0);
  EXPECT_LE(r.log.back().true_rotation_deg, 0.2);
}

TEST(Tracking, StereoEstimatesDepthBetterThanMono) {
  // Image noise of 1 gray level: the pose estimate's error along camera 1's optical axis. The
  // Cramer-Rao bound of the corner measurements gives stereo / mono = 0.38 for this rig at 0.35 m.
  Scenario sc = moving(linear(Eigen::Vector3d(0.1, 0, 0)), 6.0);
  sc.render.noise_sigma = 1.0;
  sc.detector_quad_sigma = 0.8;
  // One camera cannot tell the target from the default table's half-size tag of the same id
  // (docs/scene.md): that tag is taken off the table for this comparison of depth noise.
  std::vector<SceneTag>& tags = sc.scene_options.distractors;
  tags.erase(std::remove_if(tags.begin(), tags.end(), [&](const SceneTag& t) { return t.id == sc.tag_id; }), tags.end());
  Scenario mono = sc;
  mono.cameras = CameraMode::Mono;
  const SimulationResult s = runSimulation(sc), m = runSimulation(mono);
  ASSERT_GT(s.tracking.estimate_frames, 20);
  ASSERT_GT(m.tracking.estimate_frames, 20);
  const double ratio = s.tracking.estimate_rms_depth_mm / m.tracking.estimate_rms_depth_mm;
  EXPECT_LE(ratio, 0.5) << s.tracking.estimate_rms_depth_mm << " vs " << m.tracking.estimate_rms_depth_mm;
  EXPECT_GT(ratio, 0.15);  // and not better than physics allows by a wide margin
  EXPECT_TRUE(m.tracking.tracked);
  for (const StepLog& l : m.log) ASSERT_LE(l.cameras_used, 1);
}

namespace {
/// A pose whose acceleration and angular acceleration random-walk with white jerk of the given
/// densities (the ca model's own), measured at 30 Hz with noise sp (m) and sr (rad).
struct JerkTruth {
  double dt = 1.0 / 30, sp = 0.5e-3, sr = 0.2 * kRadPerDeg;
  Eigen::Vector3d v{0.08, -0.05, 0.03}, a{0.2, 0.0, -0.1}, w{0.1, 0.0, -0.2}, alpha{0.0, 0.3, 0.0};
  Pose truth{Quaternion::fromAxisAngle(Eigen::Vector3d(0, 1, 1), 0.4), Eigen::Vector3d(0.3, 0.1, -0.5)};
  std::mt19937_64 rng{11};
  std::normal_distribution<double> n{0, 1};
  Eigen::Vector3d randn() { return Eigen::Vector3d(n(rng), n(rng), n(rng)); }
  void step(double jerk, double angular_jerk) {
    constexpr int kSub = 20;  // integrated finer than the measurements
    for (int i = 0; i < kSub; ++i) {
      const double h = dt / kSub;
      a += jerk * std::sqrt(h) * randn();
      alpha += angular_jerk * std::sqrt(h) * randn();
      v += a * h;
      w += alpha * h;
      truth.t += v * h;
      truth.q = (Quaternion::fromRotationVector(w * h) * truth.q).normalized();
    }
  }
  Pose measured() {
    Pose z = truth;
    z.t += sp * randn();
    z.q = (Quaternion::fromRotationVector(sr * randn()) * z.q).normalized();
    return z;
  }
  PoseCovariance covariance() const {
    PoseCovariance R;
    R.position = sp * sp * Eigen::Matrix3d::Identity();
    R.rotation = sr * sr * Eigen::Matrix3d::Identity();
    return R;
  }
};

/// The mean NIS of `model` over 600 frames of jerk-driven motion (the first 60 left out).
double meanNis(MotionModel model, double jerk, double angular_jerk) {
  MotionFilterOptions o;
  o.model = model;
  o.jerk_sigma_m_s3 = jerk;
  o.angular_jerk_sigma_rad_s3 = angular_jerk;
  MotionFilter f(o);
  JerkTruth m;
  double sum = 0;
  int count = 0;
  for (int k = 0; k < 600; ++k) {
    if (k > 0) m.step(jerk, angular_jerk);
    if (!f.update(k * m.dt, m.measured(), m.covariance()) || k < 60) continue;
    sum += f.lastNis();
    ++count;
  }
  return sum / count;
}
}  // namespace

TEST(MotionFilter, ConstantAccelerationAndImmAreConsistentOnTheirOwnMotion) {
  // Motion driven by the ca model's own white jerk: the ca filter's NIS averages 3 (3 dof; over 540
  // frames the mean's 99% band is 3 +- 0.27). The imm's mixture is conservative on it (measured
  // 2.55: the spread between its models widens the innovation covariance), never overconfident.
  // (Densities that keep the truth's turn rate within a few rad/s over the 20 s.)
  const double ca = meanNis(MotionModel::ConstantAcceleration, 0.5, 0.05);
  const double imm = meanNis(MotionModel::Interacting, 0.5, 0.05);
  std::printf("mean NIS on white-jerk motion: ca %.3f, imm %.3f\n", ca, imm);
  EXPECT_NEAR(ca, 3.0, 0.27);
  EXPECT_GT(imm, 2.3);
  EXPECT_LT(imm, 3.27);
  EXPECT_EQ(parseMotionModel("imm"), MotionModel::Interacting);
  EXPECT_THROW(parseMotionModel("kalman"), InputError);
  MotionFilterOptions bad;
  bad.switch_probability = 0.9;
  EXPECT_THROW(MotionFilter{bad}, InputError);
  bad = MotionFilterOptions();
  bad.jerk_sigma_m_s3 = -1;
  EXPECT_THROW(MotionFilter{bad}, InputError);
}

TEST(MotionFilter, ImmHandsOverToAccelerationInAManoeuvreAndBack) {
  // 3 s at constant velocity, a 1.5 s turn (2 m/s^2 sideways), 3 s straight again, measured with
  // 0.5 mm of noise at 30 Hz. A quiet cv filter (0.01 m s^-1.5) smooths the straight parts and lags
  // in the turn; a loose one (footageMotion) follows the turn and the noise alike. The imm of the
  // quiet model and an acceleration model hands over to acceleration in the turn and back after:
  // straight it predicts one frame ahead better than the loose cv, in the turn far better than the
  // quiet one.
  const double dt = 1.0 / 30;
  MotionFilterOptions quiet, loose, immo;
  quiet.cv.acceleration_sigma_m_s2 = 0.01;
  loose.cv = footageMotion();
  immo.model = MotionModel::Interacting;
  immo.quiet_acceleration_sigma_m_s2 = 0.01;
  immo.jerk_sigma_m_s3 = 5.0;
  MotionFilter filters[3] = {MotionFilter(quiet), MotionFilter(loose), MotionFilter(immo)};
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0, 0.5e-3);
  PoseCovariance R;
  R.position = 0.25e-6 * Eigen::Matrix3d::Identity();
  Eigen::Vector3d p(0, 0, 0.6), v(0.2, 0, 0);
  double turn_err[3] = {0, 0, 0}, straight_err[3] = {0, 0, 0}, p_ca_turn = 0, p_ca_straight = 0;
  int turn = 0, straight = 0;
  for (int k = 0; k < 225; ++k) {
    const double t = k * dt;
    if (k > 0) {
      const Eigen::Vector3d a = t >= 3.0 && t < 4.5 ? Eigen::Vector3d(0, 2.0, 0) : Eigen::Vector3d::Zero();
      p += v * dt + 0.5 * a * dt * dt;
      v += a * dt;
    }
    const bool in_turn = t >= 3.3 && t < 4.5, settled = (t > 1.5 && t < 3.0) || t >= 6.0;
    if (in_turn || settled) {
      for (int m = 0; m < 3; ++m) (in_turn ? turn_err : straight_err)[m] += (filters[m].predict(t).t - p).norm();
      (in_turn ? p_ca_turn : p_ca_straight) += filters[2].accelerationProbability();
      ++(in_turn ? turn : straight);
    }
    const Pose z(Quaternion(), p + Eigen::Vector3d(n(rng), n(rng), n(rng)));
    for (MotionFilter& f : filters) f.update(t, z, R);
  }
  std::printf("imm: P(ca) %.2f in the turn, %.2f straight; 1-ahead error (mm) quiet cv / loose cv / imm: turn %.3f / %.3f / %.3f, "
              "straight %.3f / %.3f / %.3f\n",
              p_ca_turn / turn, p_ca_straight / straight, 1e3 * turn_err[0] / turn, 1e3 * turn_err[1] / turn, 1e3 * turn_err[2] / turn,
              1e3 * straight_err[0] / straight, 1e3 * straight_err[1] / straight, 1e3 * straight_err[2] / straight);
  EXPECT_GT(p_ca_turn / turn, 0.5);
  EXPECT_LT(p_ca_straight / straight, 0.5);
  EXPECT_LT(straight_err[2], 0.8 * straight_err[1]);
  EXPECT_LT(turn_err[2], 0.5 * turn_err[0]);
}

TEST(Tracking, TheShippedManoeuvringTargetsAreFollowed) {
  // stop_and_go.yaml (0.2 m/s reached at 2 m/s^2, 1 s moving, 0.5 s still): the constant-velocity
  // filter meets the stop-and-go target, TRUE error <= 6 mm RMS and <= 15 mm at worst.
  const SimulationResult stop = runSimulation(loadCalibratedScenario(test::sourcePath("config/scenario/stop_and_go.yaml")));
  EXPECT_LE(stop.tracking.rms_translation_mm, 6.0);
  EXPECT_LE(stop.tracking.max_translation_mm, 15.0);
  EXPECT_GE(stop.tracking.frames, 80);
  // figure8.yaml (up to 0.3 m/s and 1.5 m/s^2 per axis): the feed-forward still removes most of
  // plain PBVS's lag, at least 2.5x (3.3x measured); its constant-velocity prediction lags the
  // acceleration, which the <= 3 mm target needs a ca or imm filter in the loop for.
  Scenario eight = loadCalibratedScenario(test::sourcePath("config/scenario/figure8.yaml"));
  const SimulationResult tracked = runSimulation(eight);
  eight.controller = ControllerKind::Pbvs;
  const SimulationResult pbvs = runSimulation(eight);
  EXPECT_GE(pbvs.tracking.rms_translation_mm, 2.5 * tracked.tracking.rms_translation_mm);
  EXPECT_EQ(tracked.tracking.lost_steps, 0);
}
