// SPDX-License-Identifier: GPL-2.0-or-later
#include <gtest/gtest.h>

#include "paper/reference_setup.h"
#include "support/test_util.h"
#include "paper/pipeline.h"
#include "paper/sensitivity.h"

using namespace asv;

namespace {
paper::ReferenceSetup setup() { return paper::loadReferenceSetup(test::sourcePath("config/paper/reference.yaml")); }
}  // namespace

TEST(PaperSetup, ReconstructionPoseMatchesThePaper) {
  // docs/math.md §6: at P the tool is at (209.45, 208.72, -14.46) mm with z_T pointing straight down.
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
  // The motions' rotation angles theta_G of docs/math.md §6: 49.4, 34.5, 64.3 deg.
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
  // z_c1 spans 310..523 mm (docs/math.md §6).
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
  // docs/math.md §5: "in an ordinary rig this plane cuts through the middle of the scene": some
  // hemisphere points are near-singular for eq 21, and most are not.
  const paper::ReferenceSetup s = setup();
  const paper::ReconstructionReport r = paper::reconstructHemisphere(s, s.rig(), s.eMc1, {StereoMethod::Paper});
  std::size_t near = 0;
  for (const auto& p : r.points) near += p.stereo.status == PointStatus::NearSingular;
  EXPECT_GT(near, 0u);
  EXPECT_LT(near, r.points.size() / 4);
}


TEST(PaperChain, CalibratedReconstructionReachesThePapersAccuracy) {
  // docs/math.md §6 / issue 4: Tsai -> eq 14-17 -> eq 18 -> eq 21 on noise-free views: max <= 1e-9 mm
  // (the paper reports errors within -2e-11 .. 8e-11 mm).
  const paper::ReferenceSetup s = setup();
  const paper::CalibratedRig c = paper::calibrateChain(s, {paper::Chain::Paper, 0.0, 1});
  const paper::ReconstructionReport r = paper::reconstructHemisphere(s, c.rig(), c.eMc1, {StereoMethod::Paper});
  EXPECT_LE(r.max_error_m * 1e3, 1e-9);
  const paper::ParameterErrors e = paper::parameterErrors(s, c);
  EXPECT_LT(std::abs(e.fx1_px), 1e-9);
  EXPECT_LT(std::abs(e.fx2_px), 1e-9);
  EXPECT_LT(std::abs(e.k1), 1e-18);
  EXPECT_LT(e.eMc1.rotation_rad, 1e-12);
  EXPECT_LT(e.c2Mc1.translation_m, 1e-12);
  EXPECT_EQ(c.hand_eye.pairs_used, 3);  // the paper's three motions
  // The robust chain is exact too.
  const paper::CalibratedRig rc = paper::calibrateChain(s, {paper::Chain::Robust, 0.0, 1});
  EXPECT_LE(paper::reconstructHemisphere(s, rc.rig(), rc.eMc1, {StereoMethod::Lsq}).max_error_m * 1e3, 1e-9);
}

TEST(PaperSensitivity, HandEyeSweepIsLinear) {
  const paper::ReferenceSetup s = setup();
  const auto steps = paper::runSweep(s, paper::Sweep::HandEyeRotation, paper::referenceDeltas(paper::Sweep::HandEyeRotation));
  ASSERT_EQ(steps.size(), 11u);
  EXPECT_GE(paper::sidedLinearity(steps, false, true), 0.99);
  // Only the mapping into {R} changes: eq 21 and lsq agree exactly (same C1 points).
  for (const auto& st : steps) EXPECT_NEAR(st.paper.median_mm, st.robust.median_mm, 1e-6 + 1e-9 * st.robust.median_mm);
}

TEST(PaperSensitivity, InterCameraSweepMaxLinearOnlyWithTheRobustDepth) {
  const paper::ReferenceSetup s = setup();
  const auto steps = paper::runSweep(s, paper::Sweep::InterCameraRotation, paper::referenceDeltas(paper::Sweep::InterCameraRotation));
  EXPECT_GE(paper::sidedLinearity(steps, true, true), 0.99);
  EXPECT_LT(paper::sidedLinearity(steps, false, true), 0.9);
  EXPECT_GE(paper::sidedLinearity(steps, false, false), 0.99);  // eq 21's median is linear
  // Eq 21's maximum blows up on both signs of the error (docs/math.md §6), by orders of magnitude.
  EXPECT_GT(steps.front().paper.max_mm, 10 * steps.front().robust.max_mm);
  EXPECT_GT(steps.back().paper.max_mm, 10 * steps.back().robust.max_mm);
}

TEST(PaperSensitivity, Fig10NumeratorFixedDenominatorCrossesZero) {
  const paper::ReferenceSetup s = setup();
  std::vector<double> deltas;
  for (int i = -50; i <= 50; ++i) deltas.push_back(0.02 * i);
  const paper::PointStudy p = paper::pointStudy(s, deltas);
  bool crosses = false;
  double max_error = 0;
  for (std::size_t k = 0; k < p.samples.size(); ++k) {
    EXPECT_NEAR(p.samples[k].a, p.samples.front().a, 1e-12 * std::abs(p.samples.front().a));  // a does not depend on R
    if (k && p.samples[k].den * p.samples[k - 1].den < 0) crosses = true;
    max_error = std::max(max_error, p.samples[k].error_paper_mm);
  }
  EXPECT_TRUE(crosses);
  EXPECT_GT(max_error, 1e3);  // the depth diverges near the crossing
  // Along a latitude circle at zero error, a and b - c change sign between the same longitudes.
  const auto ring = paper::latitudeCircle(s, 30.0, 0.0);
  ASSERT_EQ(ring.size(), 36u);
  int common = 0;
  for (std::size_t k = 1; k < ring.size(); ++k) {
    const bool a_flip = ring[k].a_true * ring[k - 1].a_true < 0, d_flip = ring[k].den_true * ring[k - 1].den_true < 0;
    EXPECT_EQ(a_flip, d_flip) << "longitude " << ring[k].longitude_deg;
    common += a_flip && d_flip;
  }
  EXPECT_GE(common, 1);
}

TEST(PaperMonteCarlo, RobustChainBeatsThePapersAndIsDeterministic) {
  const paper::ReferenceSetup s = setup();
  const auto a = paper::runMonteCarlo(s, {0.5}, 9, 7);
  const auto b = paper::runMonteCarlo(s, {0.5}, 9, 7);
  ASSERT_EQ(a.size(), 9u);
  std::vector<double> paper_max, robust_max;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].paper_max_mm, b[i].paper_max_mm);
    EXPECT_EQ(a[i].robust_eMc1_rotation_deg, b[i].robust_eMc1_rotation_deg);
    paper_max.push_back(a[i].paper_max_mm);
    robust_max.push_back(a[i].robust_max_mm);
  }
  std::sort(paper_max.begin(), paper_max.end());
  std::sort(robust_max.begin(), robust_max.end());
  EXPECT_LT(robust_max[4], paper_max[4]);
}
