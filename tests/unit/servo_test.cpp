// SPDX-License-Identifier: GPL-2.0-or-later
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <dirent.h>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <string>
#include <thread>
#include <unistd.h>

#include "geometry/error.h"
#include "servo/components.h"
#include "robot/inverse_kinematics.h"
#include "sim/rig_calibration.h"
#include "sim/simulation.h"
#include "sim/worker.h"
#include "support/test_util.h"
#include "vision/scene.h"

using namespace asv;

namespace {
Scenario defaultScenario() { return loadCalibratedScenario(test::sourcePath("config/scenario/default.yaml")); }
/// This process's threads now (/proc/self/task).
int threadsNow() {
  int n = 0;
  if (DIR* d = opendir("/proc/self/task")) {
    while (const dirent* e = readdir(d)) n += e->d_name[0] != '.';
    closedir(d);
  }
  return n;
}
/// Two cameras' features are the same detections: as many, id for id, corner for corner (bit for bit).
void expectSameDetections(const CameraFeatures& a, const CameraFeatures& b, const std::string& where) {
  ASSERT_EQ(a.detections.size(), b.detections.size()) << where;
  for (std::size_t i = 0; i < a.detections.size(); ++i) {
    EXPECT_EQ(a.detections[i].id, b.detections[i].id) << where;
    for (std::size_t c = 0; c < 4; ++c) EXPECT_EQ(a.detections[i].corners[c], b.detections[i].corners[c]) << where << ", detection " << i;
  }
}
}  // namespace

TEST(Worker, RunsEachTaskOnOneThreadThatLivesAsLongAsIt) {
  const int before = threadsNow();
  ASSERT_GT(before, 0);
  std::thread::id seen;
  {
    Worker w;
    EXPECT_EQ(threadsNow(), before + 1);
    std::atomic<long> sum{0};
    for (int i = 1; i <= 500; ++i) {
      w.start([&, i] {
        sum += i;
        if (i == 1) {
          seen = std::this_thread::get_id();
        } else if (std::this_thread::get_id() != seen) {
          sum = -1'000'000;  // a task on another thread
        }
      });
      w.wait();
      if (i % 100 == 0) {
        EXPECT_EQ(threadsNow(), before + 1) << "after " << i << " tasks";
      }
    }
    EXPECT_EQ(sum.load(), 500L * 501 / 2);
    EXPECT_NE(seen, std::this_thread::get_id());
    w.wait();  // nothing started: returns at once
  }
  EXPECT_EQ(threadsNow(), before);
}

// The worker polls a while for its next task before it sleeps (worker.cpp, kPoll: 2 ms): a task
// started long after the last still runs, from either state, and an idle worker that sleeps ends.
TEST(Worker, TakesTasksWhetherPollingOrAsleepAndEndsFromEither) {
  for (const int idle_ms : {0, 1, 30}) {
    Worker w;
    int ran = 0;
    for (int i = 0; i < 5; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(idle_ms));
      w.start([&] { ++ran; });
      w.wait();
    }
    EXPECT_EQ(ran, 5) << "idle " << idle_ms << " ms between tasks";
    // A task that outlasts the caller's poll: wait() sleeps, and is woken when it returns.
    std::atomic<bool> done{false};
    w.start([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      done = true;
    });
    w.wait();
    EXPECT_TRUE(done);
    std::this_thread::sleep_for(std::chrono::milliseconds(idle_ms));
  }  // each destructor ends a worker polling (0 ms) or asleep (30 ms)
}

TEST(Worker, RethrowsWhatTheTaskThrewAndRefusesASecondStart) {
  Worker w;
  w.start([] { throw InputError("from the task"); });
  try {
    w.wait();
    FAIL() << "the task's exception was lost";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "from the task");
  }
  w.wait();  // the error was handed over once
  std::atomic<bool> go{false};
  w.start([&] {
    while (!go) std::this_thread::yield();
  });
  EXPECT_THROW(w.start([] {}), std::logic_error);
  EXPECT_THROW(w.start(nullptr), std::logic_error);
  go = true;
  w.wait();
  int ran = 0;
  w.start([&] { ++ran; });
  w.wait();
  EXPECT_EQ(ran, 1);
}

TEST(Worker, AlongsideRunsBothWaitsForBothAndRethrowsTheCallersErrorFirst) {
  Worker w;
  std::thread::id there_id, here_id;
  std::atomic<bool> there_done{false};
  w.alongside([&] {
    there_id = std::this_thread::get_id();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    there_done = true;
  }, [&] { here_id = std::this_thread::get_id(); });
  EXPECT_TRUE(there_done);  // returned only once the worker's task had
  EXPECT_NE(there_id, here_id);
  EXPECT_EQ(here_id, std::this_thread::get_id());
  // Both throw: the caller's error, and only after the worker's task has returned.
  there_done = false;
  try {
    w.alongside([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      there_done = true;
      throw InputError("there");
    }, [] { throw InputError("here"); });
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "here");
    EXPECT_TRUE(there_done);
  }
  EXPECT_NO_THROW(w.wait());  // the worker's error was consumed, not left for the next wait
  try {
    w.alongside([] { throw InputError("there"); }, [] {});
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "there");
  }
  int ran = 0;
  w.alongside({}, [&] { ++ran; });  // no worker task: just the caller's
  EXPECT_EQ(ran, 1);
}

TEST(ServoSimulation, DefaultScenarioConvergesWithStereo) {
  const Scenario sc = defaultScenario();
  const SimulationResult r = runSimulation(sc);
  ASSERT_TRUE(r.converged);
  const StepLog& last = r.log.back();
  EXPECT_LT(last.estimated_translation_mm, 0.5);  // ViSP's tutorial thresholds
  EXPECT_LT(last.estimated_rotation_deg, 0.5);
  // Issue 6's targets with the rig of the simulated calibration run (the scenario's default):
  // converged within 150 iterations, TRUE final error <= 1 mm / 0.2 deg.
  EXPECT_LE(r.iterations, 150);
  EXPECT_LE(last.true_translation_mm, 1.0);
  EXPECT_LE(last.true_rotation_deg, 0.2);
  ASSERT_TRUE(sc.calibration);
  EXPECT_EQ(sc.calibration->views_used, 15);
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

TEST(ServoComponents, WarmUpsChangeNoResult) {
  const Scenario sc = loadScenario(test::sourcePath("config/scenario/default.yaml"));
  // The cameras: a warmed-up simulator's first frame is the cold one's, corner for corner.
  const Pose rMe = sc.robot.forwardKinematics(sc.q0);
  StereoCameraSim cold(sc.scene()), warm(sc.scene());
  warm.warmUp(sc.robot.forwardKinematics(sc.q0 * 0.9));  // somewhere else: tracking must be forgotten
  const StereoCameraSim::Frame a = cold.capture(rMe, 0), b = warm.capture(rMe, 0);
  ASSERT_NO_FATAL_FAILURE(expectSameDetections(a.features1, b.features1, "camera 1"));
  ASSERT_NO_FATAL_FAILURE(expectSameDetections(a.features2, b.features2, "camera 2"));
  ASSERT_FALSE(a.features1.detections.empty());
  // And the frames after: the same tracking from there on (the warm-up's state is gone).
  for (int frame = 1; frame < 4; ++frame) {
    const StereoCameraSim::Frame c = cold.capture(rMe, frame), w = warm.capture(rMe, frame);
    cold.reacquire(c);
    warm.reacquire(w);
    ASSERT_EQ(c.features1.detections.size(), w.features1.detections.size());
    ASSERT_EQ(c.features2.detections.size(), w.features2.detections.size());
    for (std::size_t k = 0; k < c.features2.detections.size(); ++k) {
      for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(c.features2.detections[k].corners[i], w.features2.detections[k].corners[i]);
    }
  }
  // The estimator: the warm-up's own estimate of exactly projected corners is the pose it was given.
  const StereoPoseEstimator est(sc.camera1, sc.camera2, sc.eMc1, sc.eMc2, sc.tag_id, sc.tag_size_m);
  const TargetEstimate e = est.warmUp(sc.cdMo);
  ASSERT_TRUE(e.c1Mo.has_value());
  EXPECT_EQ(e.cameras, 2);
  EXPECT_LT(distance(*e.c1Mo, sc.cdMo).translation_m, 1e-9);
  EXPECT_LT(distance(*e.c1Mo, sc.cdMo).rotation_rad, 1e-9);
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
  // Plain PBVS has no model of the target: blind, it stops. (The tracking controller follows its
  // prediction instead: Tracking.OcclusionOfAMovingTarget.)
  Scenario sc = defaultScenario();
  sc.controller = ControllerKind::Pbvs;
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

TEST(ServoSimulation, SparseRegionsChangeNothingButTheCost) {
  // The default run with its tracked regions drawn as the pixels the detector reads, and drawn
  // whole: step for step the same run.
  Scenario sc = defaultScenario();
  ASSERT_TRUE(sc.realistic && sc.sparse_regions);
  const SimulationResult a = runSimulation(sc);
  sc.sparse_regions = false;
  const SimulationResult b = runSimulation(sc);
  ASSERT_TRUE(a.converged && b.converged);
  ASSERT_EQ(a.log.size(), b.log.size());
  for (std::size_t k = 0; k < a.log.size(); ++k) {
    ASSERT_EQ(a.log[k].true_translation_mm, b.log[k].true_translation_mm) << "step " << k;
    ASSERT_EQ(a.log[k].foreign_detections, b.log[k].foreign_detections) << "step " << k;
  }
  EXPECT_GT(a.sparse_regions, static_cast<long>(a.log.size()));  // most of two cameras' regions
  EXPECT_LE(a.sparse_redrawn, a.sparse_regions / 10);
  EXPECT_EQ(b.sparse_regions, 0);
  // The scenario key, and a bad value refused by name.
  std::ifstream in(test::sourcePath("config/scenario/default.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text = std::regex_replace(text, std::regex(R"(\.\./)"), test::sourcePath("config/"));
  const std::string file = (std::filesystem::temp_directory_path() / ("asv_servo_sparse_" + std::to_string(::getpid()) + ".yaml")).string();
  for (const std::string& value : {std::string("false"), std::string("maybe")}) {
    std::ofstream(file) << std::regex_replace(text, std::regex("(?:^|\n)render:\n"), "\nrender:\n  sparse_regions: " + value + "\n");
    if (value == "false") {
      EXPECT_FALSE(loadScenario(file).sparse_regions);
    } else {
      try {
        loadScenario(file);
        ADD_FAILURE() << "sparse_regions: maybe was accepted";
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("sparse_regions"), std::string::npos) << e.what();
      }
    }
  }
  std::remove(file.c_str());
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

TEST(RigCalibration, InverseKinematicsReturnsToTheSamePose) {
  const Scenario sc = defaultScenario();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int i = 0; i < 20; ++i) {
    Eigen::VectorXd q = sc.q0;
    for (Eigen::Index j = 0; j < q.size(); ++j) q[j] += u(rng);
    const Pose goal = sc.robot.forwardKinematics(q);
    Eigen::VectorXd solved;
    ASSERT_TRUE(inverseKinematics(sc.robot, goal, sc.q0, solved)) << i;
    const PoseDistance d = distance(sc.robot.forwardKinematics(solved), goal);
    EXPECT_LT(d.translation_m, 1e-9);
    EXPECT_LT(d.rotation_rad, 1e-9);
  }
  Eigen::VectorXd out;
  EXPECT_FALSE(inverseKinematics(sc.robot, Pose(Quaternion(), Eigen::Vector3d(5, 0, 0)), sc.q0, out));  // out of reach
}

TEST(RigCalibration, ImagesToRigChainRecoversTheTrueRig) {
  // The scenario as read (its own calibration not run): only its TRUE rig is used.
  const Scenario sc = loadScenario(test::sourcePath("config/scenario/default.yaml"));
  RigCalibrationOptions o;
  o.views = 10;
  o.render.noise_sigma = 1.0;
  const RigCalibrationResult r = calibrateRigInSimulation(sc, o);
  EXPECT_EQ(r.views_used, 10);
  EXPECT_LT(r.reprojection_rms_px[0], 0.2);
  EXPECT_LT(r.reprojection_rms_px[1], 0.2);
  for (const PoseDistance& e : {r.error_eMc1, r.error_eMc2, r.error_c2Mc1}) {
    EXPECT_LT(e.rotation_rad * 180 / M_PI, 0.05);
    EXPECT_LT(e.translation_m * 1e3, 0.5);
  }
  // The same against the true rig taken from the scenario here, not from the run's own figures:
  // eq 18's c2Mc1 (averaged over the views) and both hand-eye results.
  const Pose c2Mc1_true = sc.eMc2_true.inverse() * sc.eMc1_true;
  for (const auto& [found, truth] : {std::pair{r.c2Mc1, c2Mc1_true}, std::pair{r.eMc1, sc.eMc1_true}, std::pair{r.eMc2, sc.eMc2_true}}) {
    const PoseDistance d = distance(found, truth);
    EXPECT_LT(d.rotation_rad * 180 / M_PI, 0.05);
    EXPECT_LT(d.translation_m * 1e3, 0.5);
  }
  // A grid the arm cannot reach: every view unreachable, a degenerate run that says so.
  RigCalibrationOptions far = o;
  far.grid_at_tag = false;
  far.rMo = Pose(Quaternion(), Eigen::Vector3d(10, 0, 0));
  try {
    calibrateRigInSimulation(sc, far);
    ADD_FAILURE() << "no error for an unreachable grid";
  } catch (const DegenerateError& e) {
    EXPECT_NE(std::string(e.what()).find("10 unreachable"), std::string::npos) << e.what();
  }
}

TEST(StereoPoseEstimator, OnlyTheTargetsIdAndSizeCount) {
  // The scenario's rig at its desired pose; the target and a tag of the same id at half its size
  // 0.17 m away on the same plane, another id beside them.
  const Scenario sc = loadScenario(test::sourcePath("config/scenario/default.yaml"));
  const StereoPoseEstimator est(sc.camera1, sc.camera2, sc.eMc1_true, sc.eMc2_true, sc.tag_id, sc.tag_size_m);
  const Pose c1Mo = sc.cdMo;
  const Pose c2Mo = sc.eMc2_true.inverse() * sc.eMc1_true * c1Mo;
  const auto tag = [&](const Pose& cMo, const CameraModel& cam, int id, double size, const Eigen::Vector3d& centre) {
    TagDetection d;
    d.id = id;
    const double s = 0.5 * size;
    for (const Eigen::Vector3d& P : {Eigen::Vector3d(-s, -s, 0), Eigen::Vector3d(s, -s, 0), Eigen::Vector3d(s, s, 0), Eigen::Vector3d(-s, s, 0)})
      d.corners.push_back(cam.project(cMo.act(P + centre)));
    return d;
  };
  const Eigen::Vector3d away(0.07, -0.16, 0), beside(0.17, 0.06, 0);
  CameraFeatures f1, f2;
  f1.camera = 1;
  f2.camera = 2;
  // The impostor listed first in both cameras: the order must not matter.
  f1.detections = {tag(c1Mo, sc.camera1, 0, 0.05, away), tag(c1Mo, sc.camera1, 3, 0.06, beside), tag(c1Mo, sc.camera1, 0, 0.1, Eigen::Vector3d::Zero())};
  f2.detections = {tag(c2Mo, sc.camera2, 0, 0.05, away), tag(c2Mo, sc.camera2, 0, 0.1, Eigen::Vector3d::Zero())};
  TargetEstimate e = est.estimate(&f1, &f2);
  ASSERT_TRUE(e.c1Mo);
  EXPECT_EQ(e.cameras, 2);
  EXPECT_LT(distance(*e.c1Mo, c1Mo).translation_m, 1e-6);
  EXPECT_EQ(e.wrong_size, 2);  // the impostor in each camera
  EXPECT_EQ(e.foreign, 3);     // and id 3
  EXPECT_FALSE(e.ambiguous);
  // Camera 2 sees only the impostor although the target lies well inside its view: the impostor is
  // measured (paired, the wrong size), and camera 2 contradicts camera 1's other candidate too.
  // No estimate rather than a guess.
  f2.detections = {tag(c2Mo, sc.camera2, 0, 0.05, away)};
  e = est.estimate(&f1, &f2);
  EXPECT_FALSE(e.c1Mo);
  EXPECT_EQ(e.wrong_size, 2);
  // Without camera 2's features the impostor cannot be measured: camera 1 alone is ambiguous.
  e = est.estimate(&f1, nullptr);
  EXPECT_FALSE(e.c1Mo);
  EXPECT_TRUE(e.ambiguous);
  // Camera 2 sees the target only (the impostor outside its view): the pair of the right size.
  f2.detections = {tag(c2Mo, sc.camera2, 0, 0.1, Eigen::Vector3d::Zero())};
  e = est.estimate(&f1, &f2);
  ASSERT_TRUE(e.c1Mo);
  EXPECT_EQ(e.cameras, 2);
  EXPECT_LT(distance(*e.c1Mo, c1Mo).translation_m, 1e-6);
  f2.detections = {tag(c2Mo, sc.camera2, 0, 0.05, away)};
  // Both cameras see only the impostor: no estimate (a wrong-size pose would send the arm astray).
  f1.detections = {tag(c1Mo, sc.camera1, 0, 0.05, away)};
  e = est.estimate(&f1, &f2);
  EXPECT_FALSE(e.c1Mo);
  EXPECT_EQ(e.wrong_size, 2);
  // One camera alone with two candidates cannot tell them apart: ambiguous, no estimate.
  f1.detections = {tag(c1Mo, sc.camera1, 0, 0.05, away), tag(c1Mo, sc.camera1, 0, 0.1, Eigen::Vector3d::Zero())};
  e = est.estimate(&f1, nullptr);
  EXPECT_FALSE(e.c1Mo);
  EXPECT_TRUE(e.ambiguous);
  // One candidate alone: monocular as ever.
  f1.detections = {tag(c1Mo, sc.camera1, 0, 0.1, Eigen::Vector3d::Zero())};
  e = est.estimate(&f1, nullptr);
  ASSERT_TRUE(e.c1Mo);
  EXPECT_EQ(e.foreign, 0);
}

TEST(ServoComponents, TheSurveyFindsASecondTagOfTheTargetsIdComingIntoView) {
  // Camera 1 looks straight down at the table from 0.45 m and slides along the tag's y axis, so that
  // the half-size distractor bearing the target's id (config/scenes/table.yaml, at (40, 190) mm)
  // comes into view while the target stays in it. The target is tracked in its region; the newcomer
  // is in no region, so only the survey (the whole image binned, every survey_period-th frame: the
  // default 16, and 5) can find it: within a period of being wholly in view, on a survey frame, and
  // with the corners a whole-frame camera finds.
  for (const int period : {16, 5}) {
    SCOPED_TRACE("survey_period " + std::to_string(period));
    const Scenario sc = loadScenario(test::sourcePath("config/scenario/default.yaml"));
    ASSERT_TRUE(sc.realistic);
    ASSERT_EQ(sc.survey_period, 16);
    SceneSpec spec = sc.scene();
    spec.survey_period = period;
    StereoCameraSim lazy(spec), whole(spec);
    whole.setWholeFrames(true);
    const SceneRenderer truth(spec.camera1, spec.tag_id, spec.tag_size_m, spec.scene);
    const std::vector<std::vector<Eigen::Vector3d>> tags = truth.tagCorners();
    ASSERT_EQ(tags.size(), 5u);  // the target, then the distractors in order: the last one has the target's id
    const auto inView = [&](const Pose& cMo, const std::vector<Eigen::Vector3d>& corners) {
      for (const Eigen::Vector3d& P : corners) {
        Eigen::Vector2d uv;
        if (!spec.camera1.project(cMo.act(P), uv)) return false;
        if (uv.x() < 10 || uv.y() < 10 || uv.x() > spec.camera1.width() - 11 || uv.y() > spec.camera1.height() - 11) return false;
      }
      return true;
    };
    const Quaternion down = Quaternion::fromAxisAngle(Eigen::Vector3d::UnitX(), M_PI);  // the camera's z into the table
    int entered = -1, found = -1;
    constexpr int kFrames = 48;
    for (int k = 0; k < kFrames; ++k) {
      const double y = -0.14 + 0.16 * k / (kFrames - 1);  // the target's y in the camera; the distractor's is y - 0.19 m, entering the view
      const Pose c1Mo(down, Eigen::Vector3d(0.0, y, 0.45));
      const Pose rMe = spec.rMo * c1Mo.inverse() * spec.eMc1_true.inverse();
      ASSERT_TRUE(inView(c1Mo, tags.front())) << "frame " << k << ": the target left the view";
      if (entered < 0 && inView(c1Mo, tags.back())) entered = k;
      const StereoCameraSim::Frame a = lazy.capture(rMe, k), b = whole.capture(rMe, k);
      ASSERT_NO_FATAL_FAILURE(expectSameDetections(a.features1, b.features1, "frame " + std::to_string(k)));
      const long same_id = std::count_if(a.features1.detections.begin(), a.features1.detections.end(), [&](const TagDetection& d) { return d.id == spec.tag_id; });
      if (k == 0) {
        ASSERT_EQ(same_id, 1) << "the distractor must start out of view";
      }
      if (found < 0 && same_id == 2) found = k;
    }
    ASSERT_GE(entered, 1) << "the distractor never came wholly into view";
    ASSERT_LE(entered, kFrames - period - 1) << "the distractor came into view too late for a survey to be due";
    ASSERT_GE(found, entered) << "found before it was wholly in view";
    EXPECT_LE(found - entered, period) << "entered at frame " << entered << ", found at " << found;
    EXPECT_EQ(found % period, period - 1) << "found at frame " << found << ", which is not a survey frame";
    // Before the survey the tracked region is drawn sparse, on the survey frame too.
    EXPECT_GT(lazy.sparseCounts().regions, kFrames / 2);
  }
  // A period of no frames is refused, in code and in a scenario (by its field), as is a fraction.
  SceneSpec bad = loadScenario(test::sourcePath("config/scenario/default.yaml")).scene();
  bad.survey_period = 0;
  EXPECT_THROW(StereoCameraSim{bad}, InputError);
  std::ifstream in(test::sourcePath("config/scenario/default.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text = std::regex_replace(text, std::regex(R"(\.\./)"), test::sourcePath("config/"));
  const std::string file = (std::filesystem::temp_directory_path() / ("asv_servo_survey_" + std::to_string(::getpid()) + ".yaml")).string();
  for (const std::string& value : {std::string("32"), std::string("0"), std::string("2.5"), std::string("often")}) {
    std::ofstream(file) << std::regex_replace(text, std::regex("(?:^|\n)render:\n"), "\nrender:\n  survey_period: " + value + "\n");
    if (value == "32") {
      EXPECT_EQ(loadScenario(file).scene().survey_period, 32);
      continue;
    }
    try {
      loadScenario(file);
      ADD_FAILURE() << "survey_period: " << value << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("survey_period"), std::string::npos) << e.what();
    }
  }
  std::remove(file.c_str());
}

TEST(ServoComponents, RealisticSceneDrawsOnlyWhatIsDetectedAndFindsTheSame) {
  // The default scenario's scene: capture with only the detected regions drawn, and with whole
  // frames: the same detections, corner for corner, over frames of a hand that moves, speeds up,
  // stops and turns back. Once the tags are tracked, most regions are drawn as the pixels the
  // detector reads (sparse), and the detections are still the whole frame's.
  const Scenario sc = loadScenario(test::sourcePath("config/scenario/default.yaml"));
  ASSERT_TRUE(sc.realistic);
  StereoCameraSim lazy(sc.scene()), whole(sc.scene());
  whole.setWholeFrames(true);
  Eigen::VectorXd q = sc.q0;
  const Eigen::VectorXd dir = (Eigen::VectorXd(6) << 1, -0.6, 0.8, 0.5, -1, 0.7).finished();
  for (int k = 0; k < 40; ++k) {
    // Joint speed per frame (rad): ramps up, holds, stops, reverses.
    const double speed = k < 10 ? 0.0004 * k : k < 20 ? 0.004 : k < 25 ? 0.0 : -0.003;
    q += speed * dir;
    const Pose rMe = sc.robot.forwardKinematics(q);
    const StereoCameraSim::Frame a = lazy.capture(rMe, k), b = whole.capture(rMe, k);
    EXPECT_TRUE(b.whole1 && b.whole2);
    EXPECT_FALSE(a.whole1);
    ASSERT_NO_FATAL_FAILURE(expectSameDetections(a.features1, b.features1, "frame " + std::to_string(k) + ", camera 1"));
    ASSERT_NO_FATAL_FAILURE(expectSameDetections(a.features2, b.features2, "frame " + std::to_string(k) + ", camera 2"));
    // The target is seen by camera 1 where it projects.
    bool target = false;
    for (const TagDetection& d : a.features1.detections) target = target || d.id == sc.tag_id;
    EXPECT_TRUE(target) << "frame " << k;
    // The lazily drawn frame drawn whole afterwards is the whole frame.
    StereoCameraSim::Frame c;  // not a copy of a: ViSP's copy of an empty image passes memcpy a null pointer
    c.whole1 = a.whole1;
    c.whole2 = a.whole2;
    lazy.drawWhole(StereoCameraSim::Exposure{rMe, rMe, sc.rMo, sc.rMo}, k, false, false, c);
    ASSERT_TRUE(c.whole1 && c.whole2);
    for (unsigned i = 0; i < c.image1.getSize(); ++i) ASSERT_EQ(c.image1.bitmap[i], b.image1.bitmap[i]) << "frame " << k << " pixel " << i;
  }
  // Two cameras, 40 frames, one or two regions each: most drawn sparse, few drawn again.
  const StereoCameraSim::SparseCounts n = lazy.sparseCounts();
  EXPECT_GT(n.regions, 60);
  EXPECT_LT(n.redrawn, n.regions / 4);
  EXPECT_EQ(whole.sparseCounts().regions, 0);
}

TEST(ServoSimulation, APandaConvergesWithShapedCommandsAndItsReflexStopsUnshapedOnes) {
  // config/scenario/panda.yaml: Franka's published limits, limits: abort. Shaped (the default),
  // no command breaks a limit: the peak commanded acceleration and jerk stay within their limits,
  // judged at 1 kHz. Unshaped, the first camera-rate command steps the velocity within one tick:
  // the arm stops as a real Panda's reflex does, the run ends there and says why.
  Scenario sc = loadCalibratedScenario(test::sourcePath("config/scenario/panda.yaml"));
  ASSERT_TRUE(sc.command_shaping);
  const SimulationResult shaped = runSimulation(sc);
  EXPECT_TRUE(shaped.converged);
  EXPECT_TRUE(shaped.succeeded());
  EXPECT_EQ(shaped.arm.total(), 0);
  EXPECT_LE(shaped.arm.max_acceleration_ratio, 1.0 + 1e-6);
  EXPECT_LE(shaped.arm.max_jerk_ratio, 1.0 + 1e-6);
  EXPECT_GT(shaped.arm.max_acceleration_ratio, 0.5);  // the limits bind: the ramp works at them
  EXPECT_LT(shaped.log.back().true_translation_mm, 5.0);
  sc.command_shaping = false;
  const SimulationResult raw = runSimulation(sc);
  ASSERT_TRUE(raw.arm.aborted);
  EXPECT_FALSE(raw.succeeded());
  EXPECT_GE(raw.arm.count(LimitViolation::Kind::Acceleration), 1);
  EXPECT_NE(raw.arm.abort_reason.find("over its limit"), std::string::npos) << raw.arm.abort_reason;
  EXPECT_LE(raw.iterations, 2);
  // The reflex comes as the first command reaches the joints: after the loop's and the arm's latency.
  ASSERT_FALSE(raw.arm.violations.empty());
  EXPECT_NEAR(raw.arm.violations.front().time_s, sc.robot.plant().command_latency_s + 1e-3, 1e-9);
}
