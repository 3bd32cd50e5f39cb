// SPDX-License-Identifier: GPL-2.0-or-later
#include <gtest/gtest.h>

#include "paper/reference_setup.h"
#include "support/test_util.h"

using namespace asv;

namespace {
paper::ReferenceSetup setup() { return paper::loadReferenceSetup(test::sourcePath("config/paper/reference.yaml")); }
}  // namespace

TEST(PaperSetup, ReconstructionPoseMatchesThePaper) {
  // MATH.md §6: at P the tool is at (209.45, 208.72, -14.46) mm with z_T pointing straight down.
  const paper::ReferenceSetup s = setup();
  const Pose rMe = s.robot.forwardKinematics(s.reconstruction_pose);
  EXPECT_NEAR(rMe.t.x() * 1e3, 209.45, 0.01);
  EXPECT_NEAR(rMe.t.y() * 1e3, 208.72, 0.01);
  EXPECT_NEAR(rMe.t.z() * 1e3, -14.46, 0.01);
  EXPECT_GT(-rMe.rotation().col(2).z(), std::cos(0.05 * M_PI / 180.0));
}

TEST(PaperSetup, StationsAimAtTheTargetFromAbout650mm) {
  const paper::ReferenceSetup s = setup();
  ASSERT_EQ(s.stations.size(), 4u);
  const Eigen::Vector3d target = s.rMo.t;
  for (const Eigen::VectorXd& q : s.stations) {
    const Pose rMe = s.robot.forwardKinematics(q);
    const Eigen::Vector3d to_target = target - rMe.t;
    EXPECT_NEAR(to_target.norm(), 0.65, 0.05);
    // z_T points at the {W} origin within 1 deg.
    EXPECT_GT(rMe.rotation().col(2).dot(to_target.normalized()), std::cos(1.0 * M_PI / 180.0));
  }
  // The motions' rotation angles theta_G of MATH.md §6: 49.4, 34.5, 64.3 deg.
  const double expected[] = {49.4, 34.5, 64.3};
  for (int k = 0; k < 3; ++k) {
    const Pose G = s.robot.forwardKinematics(s.stations[k + 1]).inverse() * s.robot.forwardKinematics(s.stations[k]);
    EXPECT_NEAR(G.q.toAxisAngle().angle * 180.0 / M_PI, expected[k], 0.1) << "motion " << k;
  }
}

TEST(PaperReconstruct, TrueRigRecoversTheHemisphereToRoundoff) {
  const paper::ReferenceSetup s = setup();
  const paper::ReconstructionReport r = paper::reconstructHemisphere(s, s.rig(), s.eMc1, {StereoMethod::Paper});
  ASSERT_EQ(r.points.size(), 325u);
  // The paper reports errors within -2e-11 .. 8e-11 mm; the bound is 1e-9 mm.
  EXPECT_LE(r.max_error_m * 1e3, 1e-9);
  // z_c1 spans 310..523 mm (MATH.md §6).
  double zmin = 1e9, zmax = 0;
  for (const auto& p : r.points) {
    zmin = std::min(zmin, p.stereo.P_c1.z());
    zmax = std::max(zmax, p.stereo.P_c1.z());
  }
  EXPECT_NEAR(zmin * 1e3, 310, 5);
  EXPECT_NEAR(zmax * 1e3, 523, 5);
  for (StereoMethod m : {StereoMethod::Lsq, StereoMethod::Optimal, StereoMethod::Auto}) {
    EXPECT_LE(paper::reconstructHemisphere(s, s.rig(), s.eMc1, {m}).max_error_m * 1e3, 1e-9) << toString(m);
  }
}

TEST(PaperReconstruct, SingularPlaneCutsThroughTheHemisphere) {
  // MATH.md §5: "in an ordinary rig this plane cuts through the middle of the scene": some
  // hemisphere points are near-singular for eq 21, and most are not.
  const paper::ReferenceSetup s = setup();
  const paper::ReconstructionReport r = paper::reconstructHemisphere(s, s.rig(), s.eMc1, {StereoMethod::Paper});
  std::size_t near = 0;
  for (const auto& p : r.points) near += p.stereo.status == PointStatus::NearSingular;
  EXPECT_GT(near, 0u);
  EXPECT_LT(near, r.points.size() / 4);
}
