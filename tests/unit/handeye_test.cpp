// SPDX-License-Identifier: GPL-2.0-or-later
// Hand-eye at scale (pair selection linear in the views) and held-out validation with outlier views.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "calibration/cross_validation.h"
#include "calibration/dataset_io.h"
#include "calibration/hand_eye.h"
#include "calibration/peers.h"
#include "calibration/synthetic.h"
#include "calibration/verdict.h"
#include "geometry/error.h"
#include "support/handeye_data.h"
#include "support/test_util.h"

using namespace asv;

namespace {
constexpr double kDeg = M_PI / 180.0;

SyntheticHandEye synthetic(int views, double noise_deg, double noise_mm, std::uint64_t seed) {
  SyntheticHandEyeOptions o = defaultSyntheticOptions();
  o.views = views;
  o.rotation_noise_deg = noise_deg;
  o.translation_noise_mm = noise_mm;
  o.seed = seed;
  return makeSyntheticHandEye(o);
}

/// A view whose camera pose is wrong: a bad detection, or the robot moving during the exposure.
Pose corrupt(const Pose& cMo, double angle_deg, double offset_mm) {
  return Pose(Quaternion::fromAxisAngle(Eigen::Vector3d(1, 2, -1).normalized(), angle_deg * kDeg), Eigen::Vector3d(offset_mm, -offset_mm, offset_mm) * 1e-3 / std::sqrt(3.0)) * cMo;
}

std::size_t pairCount(std::size_t n, const HandEyeOptions& o) {
  std::size_t pairs = 0;
  for (std::size_t s : pairStrides(n, o)) pairs += n - s;
  return pairs;
}
}  // namespace

TEST(HandEyeScale, AllPairsUpToTheLimitThenAPairBudgetLinearInTheViews) {
  const HandEyeOptions o;  // max_partners 32
  EXPECT_EQ(pairCount(8, o), 28u);
  EXPECT_EQ(pairCount(65, o), 65u * 64u / 2u);  // every bench cell (N <= 50) uses every pair
  for (std::size_t n : {66u, 100u, 1000u, 50000u, 1000000u}) {
    const std::vector<std::size_t> s = pairStrides(n, o);
    ASSERT_FALSE(s.empty());
    EXPECT_LE(s.size(), 32u) << n;
    EXPECT_EQ(s.front(), 1u);
    EXPECT_EQ(s.back(), n - 1) << "the longest stride pairs the first and the last view";
    EXPECT_TRUE(std::adjacent_find(s.begin(), s.end(), [](auto a, auto b) { return b <= a; }) == s.end()) << "ascending";
    EXPECT_LE(pairCount(n, o), 32u * n) << n;
  }
  HandEyeOptions consecutive;
  consecutive.all_pairs = false;
  EXPECT_EQ(pairStrides(50, consecutive), std::vector<std::size_t>{1});
  HandEyeOptions bad;
  bad.max_partners = 0;
  EXPECT_THROW(pairStrides(10, bad), InputError);
}

TEST(HandEyeScale, ThePairBudgetCostsNoAccuracy) {
  // 300 views: the budget uses 20% of the 44,850 pairs. The refined solution is the same optimum;
  // the linear one (robust) about as good as with every pair.
  HandEyeOptions every;
  every.max_partners = 1000;
  std::vector<double> ratio;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const SyntheticHandEye d = synthetic(300, 0.2, 0.5, seed);
    const HandEyeResult budget = calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand);
    const HandEyeResult all = calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, every);
    EXPECT_LT(budget.pairs_used + budget.pairs_rejected, 10000);
    EXPECT_EQ(all.pairs_used + all.pairs_rejected, 300 * 299 / 2);
    EXPECT_LT(distance(budget.X, all.X).rotation_rad, 1e-7) << seed;
    EXPECT_LT(distance(budget.X, all.X).translation_m, 1e-7) << seed;
    HandEyeOptions robust;
    robust.method = HandEyeMethod::Robust;
    HandEyeOptions robust_all = every;
    robust_all.method = HandEyeMethod::Robust;
    const double e_budget = distance(calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, robust).X, d.eMc).rotation_rad;
    const double e_all = distance(calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, robust_all).X, d.eMc).rotation_rad;
    ratio.push_back(e_budget / e_all);
  }
  std::sort(ratio.begin(), ratio.end());
  EXPECT_LT(ratio[2], 1.5) << "median ratio of the linear rotation error, budget / every pair";
}

TEST(HandEyeScale, TenThousandViewsSolve) {
  const SyntheticHandEye d = synthetic(10000, 0.2, 0.5, 3);
  const HandEyeResult r = calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand);
  EXPECT_LE(r.pairs_used + r.pairs_rejected, 32 * 10000);
  // 1 sigma of eMc's rotation at 10,000 views, 0.2 deg noise: a few thousandths of a degree.
  EXPECT_LT(distance(r.X, d.eMc).rotation_rad / kDeg, 0.02);
  EXPECT_LT(distance(r.X, d.eMc).translation_m * 1e3, 0.1);
}

TEST(HandEyeCrossValidation, NoiseFreeViewsArePredictedExactly) {
  for (const HandEyeSetup setup : {HandEyeSetup::EyeInHand, HandEyeSetup::EyeToHand}) {
    SyntheticHandEye d = synthetic(8, 0.0, 0.0, 5);
    if (setup == HandEyeSetup::EyeToHand) {
      // The same chain read the other way: rMe <- its inverse (eMr plays the flange pose), so X is
      // still the chain's X and every prediction must still be exact.
      for (Pose& p : d.rMe) p = p.inverse();
    }
    const CrossValidation cv = crossValidateHandEye(d.rMe, d.cMo, setup);
    ASSERT_EQ(cv.rows.size(), 12u);
    EXPECT_EQ(cv.rows[0].method, "asv refined");
    EXPECT_TRUE(cv.rows[0].fixed_pose_estimated);
    EXPECT_EQ(cv.rows[1].method, "asv refined (averaged F)");
    for (const CrossValidationRow& row : cv.rows) {
      EXPECT_EQ(row.folds_failed, 0) << row.method << ": " << row.note;
      EXPECT_LT(row.median_rotation_deg, 1e-5) << row.method;
      EXPECT_LT(row.median_translation_mm, 1e-4) << row.method;
    }
    EXPECT_TRUE(cv.outliers.empty());
  }
}

TEST(HandEyeCrossValidation, RobotWorldPeersReturnTheirFixedPose) {
  const SyntheticHandEye d = synthetic(10, 0.0, 0.0, 2);
  for (peers::Peer p : {peers::Peer::CvShah, peers::Peer::CvLi}) {
    const peers::PeerResult r = peers::solve(p, d.rMe, d.cMo, HandEyeSetup::EyeInHand);
    ASSERT_TRUE(r.ok && r.F) << peers::toString(p);
    EXPECT_LT(distance(*r.F, d.rMo).rotation_rad, 1e-6) << peers::toString(p);
    EXPECT_LT(distance(*r.F, d.rMo).translation_m, 1e-6) << peers::toString(p);
  }
}

TEST(HandEyeSession, DroppingOutliersIsTheSolveWithoutTheFlaggedViews) {
  // The session `asv handeye --drop-outliers` runs, against its parts: one view of 12 (file index
  // 107) off by 3 deg / 20 mm is flagged, dropped by its index, and the result is calibrateHandEye
  // on the other 11, validated again; without drop_outliers nothing is dropped.
  SyntheticHandEye d = synthetic(12, 0.1, 0.3, 105);
  d.cMo[5] = corrupt(d.cMo[5], 3.0, 20.0);
  std::vector<int> indices;
  for (int i = 0; i < 12; ++i) indices.push_back(102 + i);
  HandEyeSessionOptions o;
  o.validation.peers = false;
  o.drop_outliers = true;
  const HandEyeSession s = runHandEyeSession(d.rMe, d.cMo, indices, HandEyeSetup::EyeInHand, o);
  ASSERT_TRUE(s.validation);
  ASSERT_EQ(s.validation->outliers, std::vector<std::size_t>{5});
  EXPECT_EQ(s.dropped, std::vector<int>{107});
  EXPECT_EQ(s.given, indices);
  ASSERT_EQ(s.kept.size(), 11u);
  EXPECT_EQ(std::count(s.kept.begin(), s.kept.end(), 107), 0);
  const HandEyeResult alone = calibrateHandEye(withoutViews(d.rMe, {5}), withoutViews(d.cMo, {5}), HandEyeSetup::EyeInHand);
  EXPECT_LT(distance(s.result.X, alone.X).translation_m, 1e-12);
  ASSERT_TRUE(s.after_drop);
  EXPECT_TRUE(s.after_drop->outliers.empty());
  EXPECT_LT(distance(s.result.X, d.eMc).translation_m, distance(calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand).X, d.eMc).translation_m);
  o.drop_outliers = false;
  const HandEyeSession kept = runHandEyeSession(d.rMe, d.cMo, indices, HandEyeSetup::EyeInHand, o);
  EXPECT_FALSE(kept.validation);
  EXPECT_TRUE(kept.dropped.empty());
  EXPECT_EQ(kept.kept, indices);
  EXPECT_THROW(runHandEyeSession(d.rMe, d.cMo, {1, 2}, HandEyeSetup::EyeInHand, o), InputError);
}

TEST(HandEyeCrossValidation, ACorruptedViewIsFlaggedAndDroppingItRecoversTheResult) {
  // 100 sets (25 each of 8, 12, 20, 50 views at 0.1 deg / 0.3 mm), each with one view's camera pose
  // off by 3 deg and 20 mm: the flag finds it (and only it), and the re-solve without it is closer
  // to the truth; clean, they are flagged rarely. Measured over 400 sets (100 seeds per size): 399
  // found exactly, 3 clean sets with a false flag (docs/calibration.md).
  int flagged_right = 0, false_sets = 0, trials = 0;
  std::vector<double> ratio_r, ratio_t;
  for (int views : {8, 12, 20, 50}) {
    for (std::uint64_t seed = 1; seed <= 25; ++seed) {
      SyntheticHandEye d = synthetic(views, 0.1, 0.3, 100 + seed);
      CrossValidationOptions o;
      o.peers = false;
      const CrossValidation clean = crossValidateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, o);
      false_sets += clean.outliers.empty() ? 0 : 1;
      const std::size_t bad = static_cast<std::size_t>(seed) % static_cast<std::size_t>(views);
      d.cMo[bad] = corrupt(d.cMo[bad], 3.0, 20.0);
      const CrossValidation cv = crossValidateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, o);
      ++trials;
      if (cv.outliers != std::vector<std::size_t>{bad}) continue;
      ++flagged_right;
      const PoseDistance with = distance(calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand).X, d.eMc);
      const PoseDistance without = distance(
          calibrateHandEye(withoutViews(d.rMe, cv.outliers), withoutViews(d.cMo, cv.outliers), HandEyeSetup::EyeInHand).X, d.eMc);
      ratio_r.push_back(without.rotation_rad / with.rotation_rad);
      ratio_t.push_back(without.translation_m / with.translation_m);
    }
  }
  EXPECT_GE(flagged_right, trials * 96 / 100) << "the corrupted view, and only it, of " << trials;
  EXPECT_LE(false_sets, trials * 3 / 100) << "clean sets with a false flag, of " << trials;
  std::sort(ratio_r.begin(), ratio_r.end());
  std::sort(ratio_t.begin(), ratio_t.end());
  ASSERT_FALSE(ratio_r.empty());
  EXPECT_LT(ratio_r[ratio_r.size() / 2], 0.8) << "median eMc rotation error without / with the corrupted view";
  EXPECT_LT(ratio_t[ratio_t.size() / 2], 0.8) << "median eMc translation error without / with the corrupted view";
}

TEST(HandEyeCrossValidation, PandaRecordingWithAViewCorruptedOnPurpose) {
  const std::string dir = test::datasetPath("visp-3.5-panda-poses/");
  PosePairs pairs = readPosePairs(dir + "pose_fPe_%d.yaml", dir + "pose_cPo_%d.yaml");
  ASSERT_EQ(pairs.indices.size(), 8u);
  const CrossValidation clean = crossValidateHandEye(pairs.rMe, pairs.cMo, HandEyeSetup::EyeInHand);
  EXPECT_TRUE(clean.outliers.empty());
  for (const CrossValidationRow& row : clean.rows) EXPECT_EQ(row.folds_failed, 0) << row.method << ": " << row.note;
  // The held-out medians of issue 20's table: asv refined 0.4624 deg, robust 0.4369 deg.
  EXPECT_NEAR(clean.rows[0].median_rotation_deg, 0.4624, 1e-3);
  EXPECT_NEAR(clean.rows[2].median_rotation_deg, 0.4369, 1e-3);
  EXPECT_EQ(clean.rows[2].method, "asv robust");
  for (std::size_t bad : {1u, 6u}) {
    std::vector<Pose> cMo = pairs.cMo;
    cMo[bad] = corrupt(cMo[bad], 3.0, 20.0);
    const CrossValidation cv = crossValidateHandEye(pairs.rMe, cMo, HandEyeSetup::EyeInHand);
    EXPECT_EQ(cv.outliers, std::vector<std::size_t>{bad});

  }
}

TEST(HandEyeCrossValidation, BadInputIsRefused) {
  const SyntheticHandEye d = synthetic(8, 0.2, 0.5, 1);
  const std::vector<Pose> three(d.rMe.begin(), d.rMe.begin() + 3), three_c(d.cMo.begin(), d.cMo.begin() + 3);
  EXPECT_THROW(crossValidateHandEye(three, three_c, HandEyeSetup::EyeInHand), InputError);
  EXPECT_THROW(crossValidateHandEye(d.rMe, three_c, HandEyeSetup::EyeInHand), InputError);
  CrossValidationOptions o;
  o.outlier_ratio = 1.0;
  EXPECT_THROW(crossValidateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, o), InputError);
  std::vector<Pose> nan = d.cMo;
  nan[5].t.x() = NAN;
  try {
    crossValidateHandEye(d.rMe, nan, HandEyeSetup::EyeInHand);
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("view 5"), std::string::npos) << e.what();
  }
}

TEST(HandEyeAutoNoiseModel, ScoresTheFourModelsAndSaysWhy) {
  for (int views : {8, 20}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const SyntheticHandEye d = synthetic(views, 0.2, 0.5, seed);
      const HandEyeResult r = calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand);
      ASSERT_EQ(r.model_scores.size(), 4u);
      EXPECT_EQ(r.model_scores[0].model, HandEyeNoiseModel::LeverArm);
      for (const HandEyeModelScore& sc : r.model_scores) {
        EXPECT_TRUE(std::isfinite(sc.score)) << toString(sc.model);
        EXPECT_EQ(sc.folds_failed, 0);
        if (sc.model != HandEyeNoiseModel::LeverArm) {
          EXPECT_EQ(sc.views_compared, views);
        }
        EXPECT_GE(sc.p_value, 0.0);
        EXPECT_LE(sc.p_value, 1.0);
      }
      EXPECT_NE(r.noise_model_reason.find("sign test"), std::string::npos) << r.noise_model_reason;
      // The data's own model (the lever-arm one generates them) is kept, and the result is its.
      EXPECT_EQ(r.noise_model_used, HandEyeNoiseModel::LeverArm) << r.noise_model_reason;
      HandEyeOptions lever;
      lever.noise_model = HandEyeNoiseModel::LeverArm;
      const HandEyeResult l = calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, lever);
      EXPECT_EQ(distance(l.X, r.X).rotation_rad, 0.0);
      EXPECT_TRUE(l.model_scores.empty());
    }
  }
  // Beyond auto_max_views: no cross-validation, said so.
  HandEyeOptions few;
  few.auto_max_views = 10;
  const SyntheticHandEye d = synthetic(12, 0.2, 0.5, 4);
  const HandEyeResult r = calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, few);
  EXPECT_TRUE(r.model_scores.empty());
  EXPECT_NE(r.noise_model_reason.find("without cross-validation"), std::string::npos) << r.noise_model_reason;
  // "linear" is the robust solution, with the lever-arm model's uncertainty at it.
  HandEyeOptions linear, robust;
  linear.noise_model = HandEyeNoiseModel::Linear;
  robust.method = HandEyeMethod::Robust;
  const HandEyeResult lin = calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, linear);
  EXPECT_LT(distance(lin.X, calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, robust).X).rotation_rad, 1e-15);
  EXPECT_TRUE(lin.uncertainty.has_value());
  EXPECT_EQ(parseHandEyeNoiseModel("lever-arm"), HandEyeNoiseModel::LeverArm);
  EXPECT_EQ(parseHandEyeNoiseModel("linear"), HandEyeNoiseModel::Linear);
  try {
    parseHandEyeNoiseModel("bayes");
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lever-arm"), std::string::npos) << e.what();
  }
}

TEST(HandEyeVerdict, EnoughViewsOrWhichAxisToRotateAbout) {
  // A well-spread, precise set: no need for more views.
  const SyntheticHandEye good = synthetic(30, 0.05, 0.1, 8);
  const HandEyeResult g = calibrateHandEye(good.rMe, good.cMo, HandEyeSetup::EyeInHand);
  CrossValidationOptions asv_only;
  asv_only.peers = false;
  const CrossValidation gcv = crossValidateHandEye(good.rMe, good.cMo, HandEyeSetup::EyeInHand, asv_only);
  const HandEyeVerdict gv = handEyeVerdict(g, HandEyeSetup::EyeInHand, 30, &gcv, {});
  EXPECT_TRUE(gv.precise) << gv.lines.front();
  EXPECT_FALSE(gv.add_views);
  EXPECT_NE(gv.lines.back().find("No need for more views"), std::string::npos) << gv.lines.back();
  // Motions about (nearly) one axis of the camera: add views rotating across it.
  const test::OneAxisMotions one = test::oneAxisMotions(3);
  const HandEyeResult b = calibrateHandEye(one.rMe, one.cMo, HandEyeSetup::EyeInHand);
  const HandEyeVerdict bv = handEyeVerdict(b, HandEyeSetup::EyeInHand, one.rMe.size(), nullptr, {});
  EXPECT_FALSE(bv.precise);
  EXPECT_TRUE(bv.add_views);
  const Eigen::Vector3d z_e = one.eMc.rotation().col(2);  // the camera's z axis in {E}
  EXPECT_GT(std::abs(bv.weakest.dot(z_e)), 0.9) << bv.weakest.transpose();
  ASSERT_EQ(bv.excite.size(), 2u);
  for (const Eigen::Vector3d& e : bv.excite) EXPECT_LT(std::abs(e.dot(bv.weakest)), 1e-12);
  bool says = false;
  for (const std::string& l : bv.lines) says = says || l.find("Add views") != std::string::npos;
  EXPECT_TRUE(says);
  // An outlier is named, and the verdict says to look at it.
  SyntheticHandEye d = synthetic(12, 0.1, 0.3, 9);
  d.cMo[4] = corrupt(d.cMo[4], 3.0, 20.0);
  const CrossValidation cv = crossValidateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, asv_only);
  ASSERT_EQ(cv.outliers, std::vector<std::size_t>{4});
  const HandEyeVerdict ov = handEyeVerdict(calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand), HandEyeSetup::EyeInHand, 12, &cv,
                                           {10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21});
  EXPECT_TRUE(ov.add_views);
  bool named = false;
  for (const std::string& l : ov.lines) named = named || l.find("Probable outlier: 14") != std::string::npos;
  EXPECT_TRUE(named);
  HandEyeOptions robust;
  robust.method = HandEyeMethod::Robust;
  EXPECT_THROW(handEyeVerdict(calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, robust), HandEyeSetup::EyeInHand, 12, nullptr, {}),
               InputError);
}
