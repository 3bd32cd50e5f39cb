// SPDX-License-Identifier: GPL-2.0-or-later
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "geometry/error.h"
#include "geometry/visp_bridge.h"
#include "robot/robot_io.h"
#include "support/test_util.h"

using namespace asv;
using asv::test::maxAbsDiff;

namespace {
constexpr double kDeg = M_PI / 180.0;

ScrewChain staubli() { return loadRobot(test::sourcePath("config/robots/staubli_6r.yaml")); }

Eigen::VectorXd deg(std::initializer_list<double> v) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double d : v) q[i++] = d * kDeg;
  return q;
}

Eigen::VectorXd randomJoints(std::mt19937_64& rng, std::size_t n) {
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  Eigen::VectorXd q(static_cast<Eigen::Index>(n));
  for (Eigen::Index i = 0; i < q.size(); ++i) q[i] = u(rng);
  return q;
}

// Independent formulation: each joint as a ViSP homogeneous matrix
// Trans(s) * Rot(theta S) * Trans(-s), multiplied in order, then M.
vpHomogeneousMatrix vispForwardKinematics(const ScrewChain& chain, const Eigen::VectorXd& q) {
  vpHomogeneousMatrix M;
  for (std::size_t i = 0; i < chain.dof(); ++i) {
    const ScrewJoint& j = chain.joints()[i];
    const Eigen::Vector3d tu = j.axis * q[static_cast<Eigen::Index>(i)];
    const vpHomogeneousMatrix to_point(j.point.x(), j.point.y(), j.point.z(), 0, 0, 0);
    const vpHomogeneousMatrix rot(0, 0, 0, tu.x(), tu.y(), tu.z());
    M = M * to_point * rot * to_point.inverse();
  }
  return M * visp::toVisp(chain.tool());
}

std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST(ScrewChain, PaperZeroPoseAndShoulderChecks) {
  const ScrewChain robot = staubli();
  ASSERT_EQ(robot.dof(), 6u);
  // docs/math.md §1: theta = 0 -> T = (0, 625, 625) mm; theta2 = 90 deg -> T = (0, -625, 625) mm.
  EXPECT_LT(maxAbsDiff(robot.forwardKinematics(deg({0, 0, 0, 0, 0, 0})).t, Eigen::Vector3d(0, 0.625, 0.625)), 1e-15);
  EXPECT_LT(maxAbsDiff(robot.forwardKinematics(deg({0, 90, 0, 0, 0, 0})).t, Eigen::Vector3d(0, -0.625, 0.625)), 1e-15);
  // At the zero pose z_T is +y_R, x_T = +x_R.
  const Eigen::Matrix3d R0 = robot.forwardKinematics(deg({0, 0, 0, 0, 0, 0})).rotation();
  EXPECT_LT(maxAbsDiff(R0.col(2), Eigen::Vector3d(0, 1, 0)), 1e-15);
  EXPECT_LT(maxAbsDiff(R0.col(0), Eigen::Vector3d(1, 0, 0)), 1e-15);
}

TEST(ScrewChain, WristDistanceIdentity) {
  // |T|^2 = a2^2 + d4^2 + 2 a2 d4 sin(theta3), whatever the other joints.
  const ScrewChain robot = staubli();
  std::mt19937_64 rng(11);
  for (int i = 0; i < 200; ++i) {
    const Eigen::VectorXd q = randomJoints(rng, 6);
    const double a2 = 0.625, d4 = 0.625;
    EXPECT_NEAR(robot.forwardKinematics(q).t.squaredNorm(), a2 * a2 + d4 * d4 + 2 * a2 * d4 * std::sin(q[2]), 1e-14);
  }
}

TEST(ScrewChain, AgreesWithIndependentVispProduct) {
  const ScrewChain robot = staubli();
  std::mt19937_64 rng(12);
  for (int i = 0; i < 200; ++i) {
    const Eigen::VectorXd q = randomJoints(rng, 6);
    EXPECT_LT(maxAbsDiff(robot.forwardKinematics(q).matrix(), visp::toEigen(vispForwardKinematics(robot, q))), 1e-12);
  }
}

TEST(ScrewChain, JacobianMatchesCentralDifferences) {
  const ScrewChain robot = staubli();
  std::mt19937_64 rng(13);
  const double h = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = randomJoints(rng, 6);
    const Jacobian J = robot.jacobianBase(q);
    const Jacobian eJe = robot.jacobianTool(q);
    const Pose rMe = robot.forwardKinematics(q);
    for (Eigen::Index i = 0; i < 6; ++i) {
      Eigen::VectorXd qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Pose Pp = robot.forwardKinematics(qp), Pm = robot.forwardKinematics(qm);
      const Eigen::Vector3d v = (Pp.t - Pm.t) / (2 * h);
      // omega in {R}: the rotation vector of R(q+h) R(q-h)^T over 2h.
      const Eigen::Vector3d w = (Pp.q * Pm.q.conjugate()).toRotationVector() / (2 * h);
      EXPECT_LT(maxAbsDiff(J.col(i).head<3>(), v), 1e-7) << "joint " << i + 1;
      EXPECT_LT(maxAbsDiff(J.col(i).tail<3>(), w), 1e-7) << "joint " << i + 1;
      // Tool-frame Jacobian: the same twist expressed in {T}.
      const Eigen::Matrix3d eRr = rMe.rotation().transpose();
      EXPECT_LT(maxAbsDiff(eJe.col(i).head<3>(), eRr * v), 1e-7);
      EXPECT_LT(maxAbsDiff(eJe.col(i).tail<3>(), eRr * w), 1e-7);
    }
  }
}

TEST(ScrewChain, RejectsBadJointVectors) {
  const ScrewChain robot = staubli();
  EXPECT_THROW(robot.forwardKinematics(Eigen::VectorXd::Zero(5)), InputError);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q[3] = NAN;
  EXPECT_THROW(robot.forwardKinematics(q), InputError);
  EXPECT_THROW(robot.jacobianBase(q), InputError);
}

TEST(ScrewChain, ReportsLimitViolations) {
  const ScrewChain robot = staubli();
  EXPECT_TRUE(robot.positionLimitViolations(deg({0, 0, 0, 0, 0, 0})).empty());
  const auto v = robot.positionLimitViolations(deg({170, 0, 0, 0, -110, 0}));
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0], 0u);
  EXPECT_EQ(v[1], 4u);
}

TEST(RobotIo, ClearErrorsForBadFiles) {
  EXPECT_THROW(loadRobot("/nonexistent/robot.yaml"), InputError);
  EXPECT_THROW(loadRobot(writeTemp("asv_empty_robot.yaml", "")), InputError);
  EXPECT_THROW(loadRobot(writeTemp("asv_garbled_robot.yaml", "joints: [ {axis: [0,0")), InputError);
  const std::string mm = writeTemp("asv_mm_robot.yaml",
                                   "joints:\n  - {axis: [0,0,1], point_m: [0,0,625], position_min_deg: -10, "
                                   "position_max_deg: 10, velocity_max_deg_s: 10}\n"
                                   "tool: {translation_m: [0,0,0], quaternion_wxyz: [1,0,0,0]}\n");
  try {
    loadRobot(mm);
    FAIL() << "millimetres accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("joints[0].point_m"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("millimetres"), std::string::npos) << e.what();
  }
  const std::string missing = writeTemp("asv_missing_robot.yaml",
                                        "joints:\n  - {axis: [0,0,1], point_m: [0,0,0], position_min_deg: -10, "
                                        "position_max_deg: 10}\ntool: {translation_m: [0,0,0], quaternion_wxyz: [1,0,0,0]}\n");
  try {
    loadRobot(missing);
    FAIL() << "missing field accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("velocity_max_deg_s"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadRobot(writeTemp("asv_zero_axis.yaml",
                                   "joints:\n  - {axis: [0,0,0], point_m: [0,0,0], position_min_deg: -10, "
                                   "position_max_deg: 10, velocity_max_deg_s: 10}\n"
                                   "tool: {translation_m: [0,0,0], quaternion_wxyz: [1,0,0,0]}\n")),
               InputError);
}
