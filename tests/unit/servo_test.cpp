// SPDX-License-Identifier: GPL-2.0-or-later
#include <gtest/gtest.h>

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
