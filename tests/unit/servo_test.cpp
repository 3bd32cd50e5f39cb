// SPDX-License-Identifier: GPL-2.0-or-later
#include <gtest/gtest.h>

#include <random>

#include "geometry/error.h"
#include "servo/simulation.h"
#include "support/test_util.h"

using namespace asv;

namespace {
Scenario defaultScenario() { return loadScenario(test::sourcePath("config/scenario/default.yaml")); }
}  // namespace

TEST(ServoSimulation, DefaultScenarioConvergesWithStereo) {
  const Scenario sc = defaultScenario();
  const SimulationResult r = runSimulation(sc);
  ASSERT_TRUE(r.converged);
  const StepLog& last = r.log.back();
  EXPECT_LT(last.estimated_translation_mm, 0.5);  // ViSP's tutorial thresholds
  EXPECT_LT(last.estimated_rotation_deg, 0.5);
  // The TRUE error is set by the deliberate 0.1 deg / 0.5 mm calibration error of the scenario:
  // through the stereo depth (baseline 0.12 m at 0.35 m) it amounts to a few millimetres.
  EXPECT_LT(last.true_translation_mm, 10.0);
  EXPECT_LT(last.true_rotation_deg, 1.0);
  EXPECT_LT(last.true_translation_mm, 0.1 * r.log.front().true_translation_mm);
  int stereo_steps = 0;
  for (const StepLog& l : r.log) {
    ASSERT_TRUE(l.v_c.allFinite());
    ASSERT_TRUE(l.qdot.allFinite());
    for (Eigen::Index j = 0; j < l.qdot.size(); ++j) {
      EXPECT_LE(std::abs(l.qdot[j]), sc.robot.joints()[static_cast<std::size_t>(j)].limits.velocity_max * (1 + 1e-12));
    }
    stereo_steps += l.tags_seen == 2;
  }
  EXPECT_GT(stereo_steps, r.iterations / 2);
}

TEST(ServoSimulation, PerfectCalibrationReachesTheTrueGoal) {
  Scenario sc = defaultScenario();
  sc.eMc1 = sc.eMc1_true;
  sc.eMc2 = sc.eMc2_true;
  const SimulationResult r = runSimulation(sc);
  ASSERT_TRUE(r.converged);
  EXPECT_LT(r.log.back().true_translation_mm, 1.0);
  EXPECT_LT(r.log.back().true_rotation_deg, 0.5);
}

TEST(ServoSimulation, TargetLostMeansZeroVelocityNeverNaN) {
  Scenario sc = defaultScenario();
  sc.rMo.t += Eigen::Vector3d(5.0, 0, 0);  // far outside both views
  sc.max_steps = 10;
  const SimulationResult r = runSimulation(sc);
  EXPECT_FALSE(r.converged);
  ASSERT_EQ(r.log.size(), 10u);
  for (const StepLog& l : r.log) {
    EXPECT_EQ(l.state, ServoState::TargetLost);
    EXPECT_EQ(l.qdot.norm(), 0.0);
    EXPECT_EQ(l.q, sc.q0);
  }
}

TEST(ServoScenario, BadFilesAreRejected) {
  EXPECT_THROW(loadScenario("/nonexistent/scenario.yaml"), InputError);
}

TEST(ServoSimulation, TwentySeededStartsConvergeWithinLimits) {
  const Scenario base = defaultScenario();
  std::mt19937_64 rng(61);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  for (int trial = 0; trial < 20; ++trial) {
    Scenario sc = base;
    for (Eigen::Index j = 0; j < sc.q0.size(); ++j) sc.q0[j] += u(rng) * M_PI / 180.0;
    sc.max_steps = 150;  // issue 6: converge in <= 150 iterations
    const SimulationResult r = runSimulation(sc);
    EXPECT_TRUE(r.converged) << "trial " << trial;
    for (const StepLog& l : r.log) ASSERT_TRUE(sc.robot.positionLimitViolations(l.q).empty()) << "trial " << trial;
  }
}

TEST(ServoSimulation, OcclusionStopsWithinOneStepAndRecovers) {
  Scenario sc = defaultScenario();
  sc.occlusion_start = 20;
  sc.occlusion_end = 30;
  const SimulationResult r = runSimulation(sc);
  ASSERT_TRUE(r.converged);
  ASSERT_GT(r.log.size(), 31u);
  for (int k = 20; k < 30; ++k) {
    EXPECT_EQ(r.log[static_cast<std::size_t>(k)].state, ServoState::TargetLost);
    EXPECT_EQ(r.log[static_cast<std::size_t>(k)].qdot.norm(), 0.0);
    EXPECT_EQ(r.log[static_cast<std::size_t>(k)].q, r.log[20].q);  // the robot stays where it was
  }
  EXPECT_EQ(r.log[30].state, ServoState::Recovered);
}

TEST(ServoSimulation, WrongHandEyeRotationShowsInTheTrueError) {
  // A 1 deg error in eMc1 alone: the controller's c2Mc1 = eMc2^-1 eMc1 is then off by 1 deg, the
  // inter-camera rotation error of the sensitivity study (Fig. 9: with the least-squares depth the
  // error at 1 deg is tens of mm at 0.3-0.5 m, linear in the error). The estimated error still
  // converges; the TRUE error does not.
  const Scenario base = defaultScenario();
  double previous = 0.0;
  for (double deg : {0.5, 1.0}) {
    Scenario sc = base;
    sc.eMc1 = Pose((sc.eMc1_true.q * Quaternion::fromAxisAngle(Eigen::Vector3d(1, 1, 0), deg * M_PI / 180.0)).normalized(), sc.eMc1_true.t);
    sc.eMc2 = sc.eMc2_true;
    const SimulationResult r = runSimulation(sc);
    ASSERT_TRUE(r.converged) << deg;
    const double err = r.log.back().true_translation_mm;
    EXPECT_GT(err, 5.0 * deg) << deg;
    EXPECT_LT(err, 80.0 * deg) << deg;
    if (previous > 0) {
      EXPECT_GT(err, 1.5 * previous);  // grows with the error
    }
    previous = err;
  }
}
