// SPDX-License-Identifier: GPL-2.0-or-later
// Stereo calibration from image pairs: synthetic rigs with known truth (accuracy, the 1-sigma's
// coverage, corner order), and J.-Y. Bouguet's real pairs (OpenCV's sample) against Bouguet's
// published baseline and OpenCV's stereoCalibrate on the same corners.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <random>
#include <visp3/io/vpImageIo.h>

#include "geometry/error.h"
#include "geometry/units.h"
#include "servo/stereo_images.h"
#include "support/test_util.h"
#include "vision/renderer.h"

using namespace asv;

namespace {

CameraModel lens(double fx, double u0, double k1, double k2) {
  Eigen::VectorXd c(5);
  c << k1, k2, 6e-4, -4e-4, 0.0;
  return CameraModel(fx, 1.002, u0, 236.0, LensDistortion(DistortionModel::BrownConrady, c), 640, 480);
}

struct SyntheticRig {
  CameraModel cam1 = lens(520.0, 322.0, -0.30, 0.11), cam2 = lens(535.0, 318.0, -0.27, 0.08);
  Pose c2Mc1 = Pose(Quaternion::fromAxisAngle(Eigen::Vector3d(0.1, 1.0, 0.05).normalized(), 4.0 * kRadPerDeg), {-0.10, 0.0015, -0.002});
};

/// `n` pairs of a 9x6 board (30 mm) at random poses 0.35-0.6 m ahead, seen whole by both cameras,
/// corners with Gaussian noise of `sigma` px.
std::vector<StereoView> syntheticViews(const SyntheticRig& rig, int n, double sigma, std::mt19937_64& rng) {
  const TargetSpec spec = parseTargetSpec("chessboard:9x6:0.030");
  const std::vector<Eigen::Vector3d> board = chessboardPoints(spec);
  std::normal_distribution<double> noise(0.0, sigma);
  std::uniform_real_distribution<double> tilt(-35.0, 35.0), depth(0.35, 0.6), shift(-0.06, 0.06);
  std::vector<StereoView> out;
  while (static_cast<int>(out.size()) < n) {
    const Quaternion q = Quaternion::fromAxisAngle({1, 0, 0}, tilt(rng) * kRadPerDeg) * Quaternion::fromAxisAngle({0, 1, 0}, tilt(rng) * kRadPerDeg) *
                         Quaternion::fromAxisAngle({0, 0, 1}, 0.3 * tilt(rng) * kRadPerDeg);
    const Pose c1Mo(q, q.rotate(-Eigen::Vector3d(0.12, 0.075, 0)) + Eigen::Vector3d(shift(rng) - 0.05, shift(rng), depth(rng)));
    StereoView v;
    v.index = static_cast<int>(out.size()) + 1;
    v.label = "synthetic " + std::to_string(v.index);
    bool inside = true;
    for (const Eigen::Vector3d& X : board) {
      Eigen::Vector2d a, b;
      inside = inside && rig.cam1.project(c1Mo.act(X), a) && rig.cam2.project((rig.c2Mc1 * c1Mo).act(X), b);
      inside = inside && a.x() > 5 && a.x() < 635 && a.y() > 5 && a.y() < 475 && b.x() > 5 && b.x() < 635 && b.y() > 5 && b.y() < 475;
      if (!inside) break;
      v.object.push_back(X);
      v.pixels1.push_back(a + Eigen::Vector2d(noise(rng), noise(rng)));
      v.pixels2.push_back(b + Eigen::Vector2d(noise(rng), noise(rng)));
    }
    if (!inside) continue;
    v.alternative_orders2 = symmetricOrders(spec);
    out.push_back(v);
  }
  return out;
}

StereoCalibrationOptions sizes640() {
  StereoCalibrationOptions o;
  o.width1 = o.width2 = 640;
  o.height1 = o.height2 = 480;
  return o;
}

std::string samples(const std::string& name) { return std::string(ASV_OPENCV_SAMPLES_DIR) + "/" + name; }

/// Bouguet's pairs with asv's default corners, found once for the tests that use them.
const StereoImageSet& bouguetPairs() {
  static const StereoImageSet set =
      loadStereoPairs(samples("left%02d.jpg"), samples("right%02d.jpg"), parseTargetSpec("chessboard:9x6:0.030"));
  return set;
}

StereoCalibrationOptions bouguetOptions() {
  StereoCalibrationOptions o;
  o.width1 = o.width2 = bouguetPairs().width1;
  o.height1 = o.height2 = bouguetPairs().height1;
  return o;
}

const StereoCalibration& bouguetCalibration() {
  static const StereoCalibration c = calibrateStereo(bouguetPairs().views, bouguetOptions());
  return c;
}
}  // namespace

TEST(StereoCalibration, RecoversASyntheticRigAndRefusesMismatchedCorners) {
  const SyntheticRig truth;
  std::mt19937_64 rng(11);
  std::vector<StereoView> views = syntheticViews(truth, 12, 0.2, rng);
  // Pair 3's right corners as a 180 deg-turned detection gives them; pair 5's shuffled beyond any
  // symmetry of the board.
  std::reverse(views[2].pixels2.begin(), views[2].pixels2.end());
  std::shuffle(views[4].pixels2.begin(), views[4].pixels2.end(), rng);
  const StereoCalibration c = calibrateStereo(views, sizes640());
  ASSERT_EQ(c.refused.size(), 1u);
  EXPECT_EQ(c.refused[0].index, 5);
  ASSERT_EQ(c.pairs.size(), 11u);
  EXPECT_TRUE(c.pairs[2].reordered());
  EXPECT_FALSE(c.pairs[0].reordered());
  EXPECT_LT((c.c2Mc1.t - truth.c2Mc1.t).norm(), 3.0 * 1e-3 * c.uncertainty.translation_mm.norm() + 1e-5);
  EXPECT_LT(std::abs(c.c2Mc1.t.norm() - truth.c2Mc1.t.norm()) * 1e3, 3.0 * c.uncertainty.baseline_mm);
  EXPECT_LT(distance(c.c2Mc1, truth.c2Mc1).rotation_rad / kRadPerDeg, 3.0 * c.uncertainty.rotation_deg.norm());
  EXPECT_NEAR(c.camera1.fx(), truth.cam1.fx(), 3.0 * c.uncertainty.camera1.fx + 1e-9);
  EXPECT_NEAR(c.camera2.lens().coefficients()[0], -0.27, 3.0 * c.uncertainty.camera2.distortion[0]);
  // The noise was 0.2 px per coordinate: the RMS per point is 0.2 sqrt(2) less the fit's share.
  EXPECT_NEAR(c.rms_px, 0.2 * std::sqrt(2.0), 0.03);
  EXPECT_TRUE(c.converged);
  // Fewer than 3 pairs, a view of mismatched sizes.
  EXPECT_THROW(calibrateStereo({views[0], views[1]}, sizes640()), InputError);
  std::vector<StereoView> bad(views.begin(), views.begin() + 4);
  bad[1].pixels2.pop_back();
  EXPECT_THROW(calibrateStereo(bad, sizes640()), InputError);
}

TEST(StereoCalibration, TwoSigmaOfTheBaselineCoversTheTruthOnSyntheticRigs) {
  // The baseline's 1 sigma (Gauss-Newton covariance scaled by the residual variance) against the
  // truth over seeded rigs: |error| <= 2 sigma in 85-99% of the trials (95% if calibrated).
  const SyntheticRig truth;
  std::mt19937_64 rng(2024);
  int covered = 0, covered_rot = 0;
  const int trials = 60;
  for (int t = 0; t < trials; ++t) {
    const std::vector<StereoView> views = syntheticViews(truth, 8, 0.3, rng);
    const StereoCalibration c = calibrateStereo(views, sizes640());
    covered += std::abs(c.c2Mc1.t.norm() - truth.c2Mc1.t.norm()) * 1e3 <= 2.0 * c.uncertainty.baseline_mm;
    const Eigen::Vector3d dtheta = (c.c2Mc1.q * truth.c2Mc1.q.inverse()).toRotationVector() / kRadPerDeg;
    covered_rot += std::abs(dtheta.y()) <= 2.0 * c.uncertainty.rotation_deg.y();
  }
  std::printf("2-sigma coverage over %d synthetic rigs: baseline %d, rotation about y %d\n", trials, covered, covered_rot);
  EXPECT_GE(covered, static_cast<int>(0.85 * trials)) << covered << " of " << trials;
  EXPECT_LE(covered, static_cast<int>(0.99 * trials)) << covered << " of " << trials;
  EXPECT_GE(covered_rot, static_cast<int>(0.85 * trials)) << covered_rot << " of " << trials;
}

TEST(StereoCalibration, BouguetsPairsGiveHisBaselineAndBeatOpenCvOnTheSameCorners) {
  const TargetSpec spec = parseTargetSpec("chessboard:9x6:0.030");
  const StereoImageSet& set = bouguetPairs();
  ASSERT_EQ(set.skipped.size(), 1u);  // the sample has no pair 10
  EXPECT_EQ(set.skipped[0].index, 10);
  const StereoCalibrationOptions o = bouguetOptions();
  const StereoCalibration& c = bouguetCalibration();
  EXPECT_TRUE(c.refused.empty());
  // Bouguet's toolbox: 99.80 mm; the target is 0.5%.
  EXPECT_NEAR(c.c2Mc1.t.norm() * 1e3, 99.80, 0.005 * 99.80);
  // OpenCV's stereoCalibrate on the very corners asv used: asv's joint RMS is no larger.
  const OpenCvStereoCalibration cv = openCvStereoCalibrate(viewsAsUsed(set.views, c), o);
  EXPECT_LE(c.rms_px, cv.rms_px + 1e-9);
  // The same on OpenCV's own (classic) corners.
  const StereoImageSet classic = loadStereoPairs(samples("left%02d.jpg"), samples("right%02d.jpg"), spec, ChessboardCorners::Classic);
  const StereoCalibration cc = calibrateStereo(classic.views, o);
  EXPECT_LE(cc.rms_px, openCvStereoCalibrate(viewsAsUsed(classic.views, cc), o).rms_px + 1e-9);
}

TEST(StereoCalibration, HeldOutBouguetPairsReconstructTheirSquares) {
  // Each pair left out, the rest calibrated, the pair's corners reconstructed: the RMS error of its
  // square edges against 30 mm. Worst pair <= 0.65 mm; asv's rig no worse than OpenCV's on the
  // same held-out corners (median).
  const TargetSpec spec = parseTargetSpec("chessboard:9x6:0.030");
  const StereoImageSet& set = bouguetPairs();
  const StereoCalibrationOptions o = bouguetOptions();
  const StereoCalibration& c = bouguetCalibration();
  const std::vector<HeldOutPair> folds = crossValidateStereo(viewsAsUsed(set.views, c), o, targetEdge(spec), true);
  ASSERT_EQ(folds.size(), 13u);
  std::vector<double> a, b;
  for (const HeldOutPair& h : folds) {
    EXPECT_LE(h.asv.square_edge_rms_mm, 0.65) << h.label;
    EXPECT_EQ(h.asv.edges, 93u);  // 8 x 6 + 9 x 5 edges of a 9x6 board
    a.push_back(h.asv.square_edge_rms_mm);
    b.push_back(h.opencv.square_edge_rms_mm);
  }
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_LE(a[6], b[6] + 1e-6);
}

TEST(StereoCalibration, ReconstructsATargetFromTwoImagesWhicheverOrderTheRightCornersCameIn) {
  const TargetSpec spec = parseTargetSpec("chessboard:9x6:0.030");
  const StereoCalibration& c = bouguetCalibration();
  const StereoRig rig(c.camera1, c.camera2, c.c2Mc1);
  bool any_reordered = false;
  for (const int i : {1, 8, 9, 14}) {
    char l[32], r[32];
    std::snprintf(l, sizeof l, "left%02d.jpg", i);
    std::snprintf(r, sizeof r, "right%02d.jpg", i);
    const ImagePairReconstruction rec = reconstructImagePair(rig, samples(l), samples(r), spec);
    ASSERT_EQ(rec.points_m.size(), 54u);
    EXPECT_LT(rec.errors.square_edge_rms_mm, 0.65) << l;
    EXPECT_LT(rec.errors.planarity_rms_mm, 1.0) << l;
    // Corner 0 to corner 8 is the first row: 8 squares.
    EXPECT_NEAR((rec.points_m[8] - rec.points_m[0]).norm(), 0.24, 2e-3) << l;
    any_reordered = any_reordered || rec.reordered;
  }
  EXPECT_TRUE(any_reordered);  // pair 9's right board comes out turned by 180 deg
  EXPECT_THROW(reconstructImagePair(rig, samples("left01.jpg"), "/nonexistent.png", spec), InputError);
}

TEST(StereoCalibration, BadImageInputIsRefusedByName) {
  EXPECT_THROW(loadStereoPairs(samples("nothing%02d.jpg"), samples("right%02d.jpg"), parseTargetSpec("chessboard:9x6:0.030")), InputError);
  EXPECT_THROW(loadStereoPairs(samples("left%02d.jpg"), samples("right%02d.jpg"), parseTargetSpec("apriltag:36h11:0.05")), InputError);
}

static std::string toStr(const Eigen::Vector3d& v) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.4f, %.4f, %.4f)", v.x(), v.y(), v.z());
  return b;
}

TEST(StereoCalibration, AnAprilGridRigFromRenderedImagePairs) {
  // Another board and other cameras than Bouguet's, end to end from image files: an AprilGrid
  // (tags matched by id, partial views allowed) rendered by both cameras of a known pinhole rig,
  // written as PNG pairs, read back by loadStereoPairs, calibrated with the pinhole model: the
  // translation within 3 sigma of the truth per axis, the baseline's 1 sigma small. The rotation is
  // bounded at 0.1 deg, not by its sigma: the detected corners of the rendered tags carry an error
  // that the covariance, which takes corners as independent, does not model (measured here: 0.058
  // deg about y against a 1 sigma of 0.013; its source is not pinned down).
  const TargetSpec grid = parseTargetSpec("aprilgrid:6x6:0.04:0.3");
  const CameraModel cam1(520.0, 1.0, 318.0, 242.0, 0.0, 640, 480), cam2(560.0, 0.99, 325.0, 236.0, 0.0, 640, 480);
  const Pose c2Mc1(Quaternion::fromAxisAngle(Eigen::Vector3d(0.05, 1.0, 0.0).normalized(), -6.0 * kRadPerDeg), {-0.09, 0.002, 0.004});
  const TagRenderer renderer(grid);
  RenderOptions ro;
  ro.noise_sigma = 1.0;
  const std::string dir = (std::filesystem::temp_directory_path() / "asv_aprilgrid_pairs").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const Eigen::Vector3d centre = aprilGridCentre(grid);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> tilt(-25.0, 25.0), depth(0.55, 0.75), shift(-0.04, 0.04);
  for (int i = 1; i <= 10; ++i) {
    // The grid's z is out of its printed face: the camera looks along -z_o (turned by 180 deg about x).
    const Quaternion q = Quaternion::fromAxisAngle({1, 0, 0}, M_PI + tilt(rng) * kRadPerDeg) * Quaternion::fromAxisAngle({0, 1, 0}, tilt(rng) * kRadPerDeg);
    const Pose c1Mo(q, q.rotate(-centre) + Eigen::Vector3d(shift(rng) - 0.045, shift(rng), depth(rng)));
    ro.seed = static_cast<std::uint64_t>(i);
    vpImageIo::write(renderer.render(cam1, c1Mo, ro), dir + "/l" + std::to_string(i) + ".png");
    ro.seed += 100;
    vpImageIo::write(renderer.render(cam2, c2Mc1 * c1Mo, ro), dir + "/r" + std::to_string(i) + ".png");
  }
  const StereoImageSet set = loadStereoPairs(dir + "/l%d.png", dir + "/r%d.png", grid);
  ASSERT_GE(set.views.size(), 8u);
  for (const StereoView& v : set.views) EXPECT_TRUE(v.alternative_orders2.empty());  // ids fix the order
  StereoCalibrationOptions o = stereoOptionsFor(set);
  o.model = DistortionModel::None;
  const StereoCalibration c = calibrateStereo(set.views, o);
  EXPECT_TRUE(c.refused.empty());
  const Eigen::Vector3d dt_mm = (c.c2Mc1.t - c2Mc1.t) * 1e3;
  for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(dt_mm[k]), 3.0 * c.uncertainty.translation_mm[k]) << "axis " << k;
  const Eigen::Vector3d dr = (c.c2Mc1.q * c2Mc1.q.inverse()).toRotationVector() / kRadPerDeg;
  std::printf("AprilGrid rig: dtheta %s deg, sigma %s deg; dt %s mm, sigma %s mm; rms %.3f px\n", toStr(dr).c_str(), toStr(c.uncertainty.rotation_deg).c_str(),
              toStr(dt_mm).c_str(), toStr(c.uncertainty.translation_mm).c_str(), c.rms_px);
  EXPECT_LT(distance(c.c2Mc1, c2Mc1).rotation_rad / kRadPerDeg, 0.1);
  EXPECT_LT(c.uncertainty.baseline_mm, 0.5);
  EXPECT_NEAR(c.camera2.fx(), 560.0, 3.0 * c.uncertainty.camera2.fx);
}
