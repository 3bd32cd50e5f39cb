// SPDX-License-Identifier: GPL-2.0-or-later
// The arm as a plant (robot/arm_plant.h): the shipped makers' robots against their published
// kinematics, the 1 kHz plant's latency, velocity loops, encoders and limit violations, and the
// jerk-limited shaping that keeps a command inside the limits.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "geometry/error.h"
#include "robot/arm_plant.h"
#include "robot/robot_io.h"
#include "robot/simulated_arm.h"
#include "support/test_util.h"

using namespace asv;

namespace {
constexpr double kDeg = M_PI / 180.0;

ScrewChain robotFile(const std::string& name) { return loadRobot(test::sourcePath("config/robots/" + name + ".yaml")); }

Eigen::Matrix4d dhModified(double a, double d, double alpha, double theta) {
  Eigen::Matrix4d Rx = Eigen::Matrix4d::Identity(), Tx = Eigen::Matrix4d::Identity(), Rz = Eigen::Matrix4d::Identity(),
                  Tz = Eigen::Matrix4d::Identity();
  Rx.block<3, 3>(0, 0) = Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()).toRotationMatrix();
  Tx(0, 3) = a;
  Rz.block<3, 3>(0, 0) = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Tz(2, 3) = d;
  return Rx * Tx * Rz * Tz;
}

Eigen::Matrix4d dhStandard(double a, double d, double alpha, double theta) { return dhModified(0, d, 0, theta) * dhModified(a, 0, alpha, 0); }

Eigen::Matrix4d homogeneous(const Pose& p) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 3>(0, 0) = p.rotation();
  T.block<3, 1>(0, 3) = p.t;
  return T;
}

/// A one-joint robot with the given limits and loop (position limits far away).
ScrewChain oneJoint(double v_max, double a_max, double j_max, VelocityLoop loop = {}, ArmPlantSettings plant = {}) {
  ScrewJoint j;
  j.name = "j1";
  j.axis = Eigen::Vector3d::UnitZ();
  j.point = Eigen::Vector3d::Zero();
  j.limits = {-100.0, 100.0, v_max, a_max, j_max};
  j.loop = loop;
  ScrewChain robot({j}, Pose(), "one joint");
  robot.setPlant(plant);
  return robot;
}

Eigen::VectorXd scalar(double v) { return Eigen::VectorXd::Constant(1, v); }
}  // namespace

TEST(MakersRobots, PandaAndUr5eAreTheirPublishedDhChains) {
  // Independent formulation: the makers' DH tables multiplied out, against the screw chains.
  const ScrewChain panda = robotFile("panda"), ur5e = robotFile("ur5e");
  ASSERT_EQ(panda.dof(), 7u);
  ASSERT_EQ(ur5e.dof(), 6u);
  const double pa[7] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088}, pd[7] = {0.333, 0, 0.316, 0, 0.384, 0, 0};
  const double palpha[7] = {0, -M_PI / 2, M_PI / 2, M_PI / 2, -M_PI / 2, M_PI / 2, M_PI / 2};
  const double ua[6] = {0, -0.425, -0.3922, 0, 0, 0}, ud[6] = {0.1625, 0, 0, 0.1333, 0.0997, 0.0996};
  const double ualpha[6] = {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(7);
    for (Eigen::Index i = 0; i < 7; ++i) q[i] = u(rng);
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 7; ++i) T = T * dhModified(pa[i], pd[i], palpha[i], q[i]);
    T = T * dhModified(0, 0.107, 0, 0);  // the flange
    EXPECT_LT(test::maxAbsDiff(homogeneous(panda.forwardKinematics(q)), T), 1e-12) << "panda, trial " << trial;
    Eigen::Matrix4d U = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 6; ++i) U = U * dhStandard(ua[i], ud[i], ualpha[i], q[i]);
    EXPECT_LT(test::maxAbsDiff(homogeneous(ur5e.forwardKinematics(q.head(6))), U), 1e-12) << "ur5e, trial " << trial;
  }
  // Franka's published limits (rad, rad/s, rad/s^2, rad/s^3), read back in SI.
  const double acc[7] = {15, 7.5, 10, 12.5, 15, 20, 20}, jerk[7] = {7500, 3750, 5000, 6250, 7500, 10000, 10000};
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_NEAR(panda.joints()[i].limits.acceleration_max, acc[i], 1e-6);
    EXPECT_NEAR(panda.joints()[i].limits.jerk_max, jerk[i], 1e-3);
    EXPECT_NEAR(panda.joints()[i].limits.velocity_max, i < 4 ? 2.175 : 2.61, 1e-6);
  }
  EXPECT_NEAR(panda.joints()[3].limits.position_max, -0.0698, 1e-6);
  EXPECT_EQ(panda.plant().limits, LimitPolicy::Abort);
  EXPECT_EQ(ur5e.plant().limits, LimitPolicy::Clamp);
  EXPECT_FALSE(panda.ideal());
  EXPECT_TRUE(robotFile("staubli_6r").ideal());  // a file without dynamics: today's ideal arm
}

TEST(JerkLimitedRamp, NeverBreaksALimitAndLandsOnEachTarget) {
  // Targets held for a control period (30 Hz) and jumping at random, judged as the plant judges:
  // differences of the velocity at 1 kHz.
  const JointLimits l{-10, 10, 2.0, 7.5, 3750.0};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-3.0, 3.0);  // beyond the velocity limit too
  JerkLimitedRamp ramp;
  double v_prev = 0, a_prev = 0, max_a = 0, max_j = 0, max_v = 0;
  int landed = 0;
  for (int period = 0; period < 300; ++period) {
    const double target = period % 10 == 9 ? 0.0 : u(rng);
    for (int k = 0; k < 600; ++k) {  // 0.6 s: enough to arrive from anywhere (4 rad/s / 7.5 rad/s^2 + 7.5 / 3750 s)
      const double v = ramp.step(target, 1e-3, l);
      const double a = (v - v_prev) / 1e-3;
      max_v = std::max(max_v, std::abs(v));
      max_a = std::max(max_a, std::abs(a));
      max_j = std::max(max_j, std::abs(a - a_prev) / 1e-3);
      v_prev = v;
      a_prev = a;
    }
    const double goal = std::clamp(target, -2.0, 2.0);
    if (std::abs(v_prev - goal) < 1e-12 && std::abs(a_prev) < 1e-9) ++landed;
  }
  EXPECT_LE(max_v, 2.0 * (1 + 1e-9));
  EXPECT_LE(max_a, 7.5 * (1 + 1e-6));
  EXPECT_LE(max_j, 3750.0 * (1 + 1e-6));
  EXPECT_GT(max_a, 7.5 * 0.99);  // and it uses them
  EXPECT_EQ(landed, 300);
}

TEST(ArmPlant, AStepCommandBreaksTheLimitsOnceEachAndShapingBreaksNone) {
  for (const bool shaping : {false, true}) {
    const ScrewChain robot = oneJoint(2.0, 7.5, 3750.0);
    ArmPlant arm(robot, scalar(0.0));
    arm.setShaping(shaping);
    arm.command(scalar(1.0));  // a step, as a controller at camera rate sends
    arm.step(0.5);
    arm.command(scalar(-1.0));
    arm.step(0.5);
    const PlantRecord& r = arm.record();
    if (!shaping) {
      // Each step breaks the acceleration and the jerk limit at its first tick (one violation
      // each, however long it lasts), never the velocity limit; the arm clamps and follows.
      EXPECT_EQ(r.count(LimitViolation::Kind::Acceleration), 2);
      EXPECT_EQ(r.count(LimitViolation::Kind::Jerk), 2);
      EXPECT_EQ(r.count(LimitViolation::Kind::Velocity), 0);
      ASSERT_FALSE(r.violations.empty());
      EXPECT_NEAR(r.violations.front().time_s, 1e-3, 1e-12);
      ASSERT_EQ(r.violations.size(), 4u);
      EXPECT_NEAR(r.violations[2].time_s, 0.501, 1e-9);
      EXPECT_NEAR(r.max_acceleration_ratio, 2000.0 / 7.5, 1e-6);  // the second step: from 1 to -1 rad/s in a tick
      EXPECT_FALSE(r.aborted);
    } else {
      EXPECT_EQ(r.total(), 0);
      EXPECT_LE(r.max_acceleration_ratio, 1 + 1e-6);
      EXPECT_LE(r.max_jerk_ratio, 1 + 1e-6);
    }
    EXPECT_NEAR(arm.qdot()[0], -1.0, 1e-12);  // arrived either way: the clamp is the same ramp
  }
}

TEST(ArmPlant, AbortStopsTheArmAndSaysWhy) {
  ArmPlantSettings s;
  s.limits = LimitPolicy::Abort;
  const ScrewChain robot = oneJoint(2.0, 7.5, 3750.0, {}, s);
  ArmPlant arm(robot, scalar(0.0));
  arm.command(scalar(0.001));  // 1 rad/s^2 over one tick: within 7.5; 1000 rad/s^3: within 3750
  arm.step(0.1);
  EXPECT_FALSE(arm.record().aborted);
  arm.command(scalar(0.5));  // 499 rad/s^2 in a tick
  arm.step(0.2);
  ASSERT_TRUE(arm.record().aborted);
  const int at_abort = arm.record().total();  // the acceleration and the jerk, in the same tick
  EXPECT_EQ(at_abort, 2);
  EXPECT_NE(arm.record().abort_reason.find("joint j1"), std::string::npos) << arm.record().abort_reason;
  EXPECT_NE(arm.record().abort_reason.find("acceleration"), std::string::npos) << arm.record().abort_reason;
  EXPECT_NE(arm.record().abort_reason.find("t = 0.101 s"), std::string::npos) << arm.record().abort_reason;
  // It came to rest within its limits and ignores what follows.
  EXPECT_EQ(arm.qdot()[0], 0.0);
  const double q_stop = arm.q()[0];
  arm.command(scalar(1.0));
  arm.step(0.5);
  EXPECT_EQ(arm.q()[0], q_stop);
  EXPECT_EQ(arm.record().total(), at_abort);
}

TEST(ArmPlant, LatencyLoopsAndEncodersAreThePublishedResponses) {
  // Latency: nothing moves for command_latency_s.
  {
    ArmPlantSettings s;
    s.command_latency_s = 0.005;
    const ScrewChain robot = oneJoint(2.0, 0, 0, {}, s);
    ArmPlant arm(robot, scalar(0.0));
    arm.command(scalar(1.0));
    arm.step(0.005);
    EXPECT_EQ(arm.q()[0], 0.0);
    EXPECT_EQ(arm.qdot()[0], 0.0);
    arm.step(0.001);
    EXPECT_EQ(arm.qdot()[0], 1.0);
    EXPECT_NEAR(arm.q()[0], 0.001, 1e-15);
    EXPECT_NEAR(arm.effectiveDelay(), 0.005, 1e-15);
  }
  // First order: 1 - e^-1 of a step after one time constant (exact at the ticks).
  {
    VelocityLoop loop;
    loop.time_constant_s = 0.02;
    const ScrewChain robot = oneJoint(2.0, 0, 0, loop);
    ArmPlant arm(robot, scalar(0.0));
    arm.command(scalar(1.0));
    arm.step(0.02);
    EXPECT_NEAR(arm.qdot()[0], 1.0 - std::exp(-1.0), 1e-12);
    EXPECT_NEAR(arm.effectiveDelay(), 0.02, 1e-15);
  }
  // Second order: the step response's overshoot exp(-zeta pi / sqrt(1 - zeta^2)).
  {
    VelocityLoop loop;
    loop.bandwidth_hz = 5.0;
    loop.damping = 0.3;
    const ScrewChain robot = oneJoint(5.0, 0, 0, loop);
    ArmPlant arm(robot, scalar(0.0));
    arm.command(scalar(1.0));
    double peak = 0;
    for (int k = 0; k < 1000; ++k) {
      arm.step(1e-3);
      peak = std::max(peak, arm.qdot()[0]);
    }
    EXPECT_NEAR(peak - 1.0, std::exp(-0.3 * M_PI / std::sqrt(1 - 0.09)), 0.01);
    EXPECT_NEAR(arm.qdot()[0], 1.0, 1e-3);
  }
  // Encoders: multiples of the resolution, within half of it of the truth.
  {
    ArmPlantSettings s;
    s.encoder_resolution_rad = 0.01 * kDeg;
    const ScrewChain robot = oneJoint(2.0, 0, 0, {}, s);
    ArmPlant arm(robot, scalar(0.0));
    arm.command(scalar(0.37));
    for (int k = 0; k < 50; ++k) {
      arm.step(0.0013);
      const double e = arm.encoders()[0];
      EXPECT_NEAR(std::remainder(e, s.encoder_resolution_rad), 0.0, 1e-12);
      EXPECT_LE(std::abs(e - arm.q()[0]), 0.5 * s.encoder_resolution_rad + 1e-15);
    }
  }
}

TEST(ArmPlant, APositionLimitStopsTheJointAndCountsOnce) {
  ScrewJoint j;
  j.axis = Eigen::Vector3d::UnitZ();
  j.point = Eigen::Vector3d::Zero();
  j.limits = {-0.1, 0.1, 2.0, 0, 0};
  j.loop.time_constant_s = 0.01;
  const ScrewChain robot({j}, Pose(), "limited");
  SimulatedArm arm(robot, scalar(0.0));
  arm.command(scalar(1.0));
  arm.step(1.0);
  EXPECT_EQ(arm.q()[0], 0.1);
  EXPECT_EQ(arm.qdot()[0], 0.0);
  EXPECT_EQ(arm.record().count(LimitViolation::Kind::Position), 1);
}

TEST(SimulatedArm, ARobotFileWithoutDynamicsIsTheIdealArm) {
  const ScrewChain robot = robotFile("staubli_6r");
  SimulatedArm arm(robot, Eigen::VectorXd::Zero(6));
  Eigen::VectorXd qdot(6);
  qdot << 0.1, -0.2, 10.0, 0.0, 0.3, -0.4;  // joint 3 over its 255 deg/s
  arm.command(qdot);
  arm.step(0.04);
  Eigen::VectorXd expected = qdot;
  expected[2] = robot.joints()[2].limits.velocity_max;
  EXPECT_EQ(arm.qdot(), expected);
  EXPECT_EQ(arm.q(), expected * 0.04);  // one Euler step, bit for bit as before the plant
  EXPECT_EQ(arm.encoders(), arm.q());
  EXPECT_EQ(arm.record().total(), 0);
}

TEST(RobotIo, DynamicsKeysAreReadInSiAndCheckedKeyByKey) {
  const std::string head = "joints:\n  - {axis: [0,0,1], point_m: [0,0,0], position_min_deg: -10, position_max_deg: 10, velocity_max_deg_s: 10";
  const std::string tool = "}\ntool: {translation_m: [0,0,0], quaternion_wxyz: [1,0,0,0]}\n";
  const auto file = [&](const std::string& name, const std::string& joint, const std::string& top = "") {
    const std::string path = (std::filesystem::temp_directory_path() / name).string();
    std::ofstream(path) << top << head << joint << tool;
    return path;
  };
  const ScrewChain r = loadRobot(file("asv_dyn.yaml", ", acceleration_max_deg_s2: 180, jerk_max_deg_s3: 1800, velocity_bandwidth_hz: 8, velocity_damping: 0.9",
                                      "command_latency_s: 0.003\nencoder_resolution_deg: 0.01\nlimits: abort\n"));
  EXPECT_NEAR(r.joints()[0].limits.acceleration_max, M_PI, 1e-12);
  EXPECT_NEAR(r.joints()[0].limits.jerk_max, 10 * M_PI, 1e-12);
  EXPECT_EQ(r.joints()[0].loop.bandwidth_hz, 8.0);
  EXPECT_EQ(r.joints()[0].loop.damping, 0.9);
  EXPECT_EQ(r.plant().command_latency_s, 0.003);
  EXPECT_NEAR(r.plant().encoder_resolution_rad, 0.01 * kDeg, 1e-15);
  EXPECT_EQ(r.plant().limits, LimitPolicy::Abort);
  const auto refused = [&](const std::string& name, const std::string& joint, const std::string& top, const std::string& says) {
    try {
      loadRobot(file(name, joint, top));
      ADD_FAILURE() << name << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << name << ": " << e.what();
    }
  };
  refused("asv_dyn_typo.yaml", ", acceleration_max_deg_s: 180", "", "acceleration_max_deg_s");
  refused("asv_dyn_both.yaml", ", velocity_time_constant_s: 0.01, velocity_bandwidth_hz: 8", "", "not both");
  refused("asv_dyn_damping.yaml", ", velocity_damping: 0.7", "", "velocity_bandwidth_hz");
  refused("asv_dyn_policy.yaml", "", "limits: stop\n", "clamp or abort");
  refused("asv_dyn_top.yaml", "", "latency_s: 0.01\n", "latency_s");
  refused("asv_dyn_negative.yaml", ", jerk_max_deg_s3: -5", "", "jerk_max_deg_s3");
  refused("asv_dyn_fast.yaml", ", velocity_time_constant_s: 0.0005", "", "velocity_time_constant_s");
}
