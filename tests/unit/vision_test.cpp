// SPDX-License-Identifier: GPL-2.0-or-later
// The real ViSP recordings, images -> target poses -> hand-eye, against ViSP's published results.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <random>

#include <filesystem>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <visp3/io/vpImageIo.h>

#include "calibration/dataset_io.h"
#include "calibration/peers.h"
#include "camera/camera_io.h"
#include "geometry/error.h"
#include "support/test_util.h"
#include "vision/target_finder.h"
#include "stereo/target_pose_stereo.h"
#include "vision/detector.h"
#include "vision/renderer.h"
#include "vision/scene.h"

using namespace asv;

namespace {
struct Recording {
  std::vector<Pose> rMe, cMo;
};

Recording load(const std::string& dir, const std::string& camera, const std::string& target, bool visp_compatible) {
  const vpCameraParameters cam = readVispCameraXml(test::datasetPath(dir + "/" + camera)).parameters;
  const TargetSpec spec = parseTargetSpec(target);
  Recording r;
  TargetFinder finder(spec, visp_compatible);
  for (int i = 1; i <= 8; ++i) {
    vpImage<unsigned char> I;
    vpImageIo::read(I, test::datasetPath(dir + "/franka_image-" + std::to_string(i) + ".png"));
    const auto pose = finder.find(I, cam);
    EXPECT_TRUE(pose.has_value()) << dir << " image " << i;
    if (!pose) continue;
    EXPECT_LT(pose->reprojection_rms_px, 1.0);
    r.cMo.push_back(pose->cMo);
    r.rMe.push_back(readVispPoseYaml(test::datasetPath(dir + "/franka_pose_rPe_" + std::to_string(i) + ".yaml")));
  }
  return r;
}
}  // namespace

TEST(RealRecordings, EyeInHandChessboardReproducesViSPAndBeatsItsResidual) {
  const Recording r = load("visp-3.7-franka-eye-in-hand", "franka_camera.xml", "chessboard:9x6:0.0236", false);
  ASSERT_EQ(r.cMo.size(), 8u);
  const peers::PeerResult visp = peers::solve(peers::Peer::Visp, r.rMe, r.cMo, HandEyeSetup::EyeInHand);
  ASSERT_TRUE(visp.ok);
  // ViSP's published eMc and mean rMo residual (datasets README).
  EXPECT_LT((visp.X.t - Eigen::Vector3d(0.057715, -0.033925, -0.042277)).norm(), 2e-6);
  EXPECT_LT((visp.X.q.toRotationVector() - Eigen::Vector3d(0.0017835, 0.0091737, 1.5817824)).norm(), 2e-5);
  HandEyeResult visp_res;
  computeVispResidual(r.rMe, r.cMo, HandEyeSetup::EyeInHand, visp.X, visp_res);
  EXPECT_NEAR(visp_res.residual_rotation_deg, 0.4559, 2e-4);
  EXPECT_NEAR(visp_res.residual_translation_mm, 5.4122, 2e-3);
  const HandEyeResult asv_res = calibrateHandEye(r.rMe, r.cMo, HandEyeSetup::EyeInHand);
  EXPECT_LT(asv_res.residual_rotation_deg, visp_res.residual_rotation_deg);
  EXPECT_LT(asv_res.residual_translation_mm, visp_res.residual_translation_mm);
}

TEST(RealRecordings, EyeToHandAprilTagAgainstViSPsPublishedResult) {
  const Recording r = load("visp-3.7-franka-eye-to-hand", "franka_camera_visp.xml", "apriltag:36h11:0.048", true);
  ASSERT_EQ(r.cMo.size(), 8u);
  const peers::PeerResult visp = peers::solve(peers::Peer::Visp, r.rMe, r.cMo, HandEyeSetup::EyeToHand);
  ASSERT_TRUE(visp.ok);
  // ViSP 3.7's published rMc, within 0.3 mm (its bundled detector is newer than 3.5's).
  EXPECT_LT((visp.X.t - Eigen::Vector3d(0.954036, -0.051236, 0.476220)).norm(), 3e-4);
  HandEyeResult visp_res;
  computeVispResidual(r.rMe, r.cMo, HandEyeSetup::EyeToHand, visp.X, visp_res);
  EXPECT_NEAR(visp_res.residual_rotation_deg, 0.5117, 0.01);
  EXPECT_NEAR(visp_res.residual_translation_mm, 2.3504, 0.02);
  // asv below ViSP's published residual on both counts.
  const HandEyeResult asv_res = calibrateHandEye(r.rMe, r.cMo, HandEyeSetup::EyeToHand);
  EXPECT_LT(asv_res.residual_rotation_deg, 0.5117);
  EXPECT_LT(asv_res.residual_translation_mm, 2.3504);
  EXPECT_LT(distance(asv_res.X, visp.X).translation_m, 1e-3);
  // Factory intrinsics: ViSP's own figure is about 1.144 deg / 5.57 mm (intrinsics matter).
  const Recording f = load("visp-3.7-franka-eye-to-hand", "franka_camera.xml", "apriltag:36h11:0.048", true);
  const peers::PeerResult vf = peers::solve(peers::Peer::Visp, f.rMe, f.cMo, HandEyeSetup::EyeToHand);
  HandEyeResult vf_res;
  computeVispResidual(f.rMe, f.cMo, HandEyeSetup::EyeToHand, vf.X, vf_res);
  EXPECT_NEAR(vf_res.residual_rotation_deg, 1.144, 0.01);
  EXPECT_NEAR(vf_res.residual_translation_mm, 5.57, 0.05);
}

TEST(Vision, TargetSpecsAndMissingTargets) {
  EXPECT_EQ(parseTargetSpec("chessboard:9x6:0.0236").cols, 9);
  EXPECT_EQ(parseTargetSpec("apriltag:36h11:0.048").tag_size_m, 0.048);
  for (const char* bad : {"chessboard:9x6:23.6", "chessboard:1x6:0.02", "apriltag:25h9:0.05", "circles:4x4:0.02", "apriltag:36h11:-1"}) {
    EXPECT_THROW(parseTargetSpec(bad), InputError) << bad;
  }
  const vpImage<unsigned char> blank(480, 640, 128);
  const vpCameraParameters cam(600, 600, 320, 240);
  EXPECT_FALSE(targetPoseFromImage(blank, parseTargetSpec("chessboard:9x6:0.0236"), cam, false).has_value());
  EXPECT_FALSE(targetPoseFromImage(blank, parseTargetSpec("apriltag:36h11:0.048"), cam, false).has_value());
  EXPECT_THROW(estimateTargetPose({{0, 0, 0}}, {{1, 1}}, cam), InputError);
}


namespace {
double cornerRms(const std::vector<Eigen::Vector2d>& detected, const std::vector<Eigen::Vector2d>& truth) {
  double sum = 0;
  for (const auto& c : detected) {
    double best = INFINITY;
    for (const auto& t : truth) best = std::min(best, (c - t).squaredNorm());
    sum += best;
  }
  return std::sqrt(sum / static_cast<double>(detected.size()));
}

/// A tag facing the camera (its z towards the camera: R_x(pi) times a small tilt), about `depth` away.
Pose randomTagPose(std::mt19937_64& rng, double depth) {
  std::uniform_real_distribution<double> u(-1, 1);
  const Quaternion facing = Quaternion::fromAxisAngle(Eigen::Vector3d::UnitX(), M_PI);
  return {(facing * Quaternion::fromEulerXYZ({0.3 * u(rng), 0.3 * u(rng), u(rng)})).normalized(),
          Eigen::Vector3d(0.03 * u(rng), 0.03 * u(rng), depth + 0.05 * u(rng))};
}
}  // namespace

TEST(Renderer, DetectedCornersWithinATenthOfAPixelAfterTheHalfPixelFix) {
  const TargetSpec spec = parseTargetSpec("apriltag:36h11:0.1");
  const TagRenderer renderer(spec, 7);
  std::mt19937_64 rng(51);
  AprilTagDetector shifted_detector(spec, true), raw_detector(spec, false);
  for (const CameraModel& cam : {CameraModel(600, 1.0, 319.5, 239.5, 0.0, 640, 480), CameraModel(600, 1.0, 319.5, 239.5, 3e-7, 640, 480)}) {
    double fixed2 = 0, raw2 = 0;  // sums of squared per-image RMS: the RMS over all corners
    const int n = 10;
    for (int k = 0; k < n; ++k) {
      const Pose cMo = randomTagPose(rng, 0.5);
      const vpImage<unsigned char> I = renderer.render(cam, cMo);
      std::vector<Eigen::Vector2d> truth;
      for (const auto& P : renderer.corners()) truth.push_back(cam.project(cMo.act(P)));
      const auto shifted = shifted_detector.detect(I);
      const auto unshifted = raw_detector.detect(I);
      ASSERT_EQ(shifted.size(), 1u);
      EXPECT_EQ(shifted[0].id, 7);
      fixed2 += std::pow(cornerRms(shifted[0].corners, truth), 2);
      raw2 += std::pow(cornerRms(unshifted[0].corners, truth), 2);
    }
    const double fixed = std::sqrt(fixed2 / n), raw = std::sqrt(raw2 / n);
    // issue 5: corner RMS <= 0.1 px on noise-free anti-aliased renders; the distortion remap adds a
    // second bilinear interpolation, measured 0.104 px here.
    EXPECT_LE(fixed, cam.k() == 0.0 ? 0.1 : 0.12) << "k = " << cam.k();
    EXPECT_GT(raw, 0.5);                         // the detector's own corners are ~(0.5, 0.5) px off
  }
}

TEST(Renderer, TagBehindTheCameraOrTurnedAwayIsBackground) {
  // vpImageSimulator 3.5 segfaulted on the first of these poses (found by the LCM fuzz test).
  const TargetSpec spec = parseTargetSpec("apriltag:36h11:0.1");
  const TagRenderer renderer(spec, 0);
  const CameraModel cam(800, 1.02, 640, 512, 2e-8, 1280, 1024);
  RenderOptions o;
  o.supersample = 1;
  for (const Pose& cMo : {Pose(Quaternion(), Eigen::Vector3d(0, 0, -0.4)),                                      // behind, facing away
                          Pose(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitX(), M_PI), Eigen::Vector3d(0, 0, -0.4)),  // behind
                          Pose(Quaternion(), Eigen::Vector3d(0, 0, 0.4))}) {                                     // in front, back side
    const vpImage<unsigned char> I = renderer.render(cam, cMo, o);
    ASSERT_EQ(I.getWidth(), 1280u);
    unsigned differ = 0;
    for (unsigned i = 0; i < I.getSize(); ++i) differ += I.bitmap[i] != o.background;
    EXPECT_EQ(differ, 0u);
  }
  // The same tag turned towards the camera is drawn, and only around its projection.
  const Pose seen(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitX(), M_PI), Eigen::Vector3d(0.05, 0, 0.4));
  const vpImage<unsigned char> I = renderer.render(cam, seen, o);
  int umin = 1 << 30, umax = -1;
  for (unsigned v = 0; v < I.getHeight(); ++v)
    for (unsigned u = 0; u < I.getWidth(); ++u)
      if (I[v][u] != o.background) umin = std::min(umin, int(u)), umax = std::max(umax, int(u));
  Eigen::Vector2d a, b;
  // The white border of the 10-cell texture spans 1.25 tag sizes: 0.125 m at 0.4 m, fx = 800: 250 px.
  ASSERT_TRUE(cam.project(Eigen::Vector3d(0.05 - 0.0625, 0, 0.4), a) && cam.project(Eigen::Vector3d(0.05 + 0.0625, 0, 0.4), b));
  EXPECT_NEAR(umin, a.x(), 2.0);
  EXPECT_NEAR(umax, b.x(), 2.0);
}

TEST(AprilGrid, SpecsFromTextAndKalibrYaml) {
  const TargetSpec g = parseTargetSpec("aprilgrid:6x4:0.04:0.3");
  EXPECT_EQ(g.kind, TargetSpec::Kind::AprilGrid);
  EXPECT_EQ(g.cols, 6);
  EXPECT_EQ(g.rows, 4);
  const std::string file = (std::filesystem::temp_directory_path() / "asv_kalibr_grid.yaml").string();
  std::ofstream(file) << "target_type: 'aprilgrid'\ntagCols: 5\ntagRows: 7\ntagSize: 0.088\ntagSpacing: 0.3\n";
  const TargetSpec k = parseTargetSpec("aprilgrid:" + file);
  EXPECT_EQ(k.cols, 5);
  EXPECT_EQ(k.rows, 7);
  EXPECT_DOUBLE_EQ(k.tag_size_m, 0.088);
  // Tag 7 of a 5-column grid: row 1, column 2; corners in ViSP's order, pitch = size (1 + spacing).
  const auto c = aprilGridTagCorners(k, 7);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_NEAR(c[0].x(), 2 * 0.088 * 1.3, 1e-15);
  EXPECT_NEAR(c[0].y(), 1 * 0.088 * 1.3, 1e-15);
  EXPECT_NEAR(c[2].x() - c[0].x(), 0.088, 1e-15);
  EXPECT_TRUE(aprilGridTagCorners(k, 35).empty());
  std::ofstream(file) << "target_type: 'checkerboard'\ntagCols: 5\n";
  EXPECT_THROW(parseTargetSpec("aprilgrid:" + file), InputError);
  EXPECT_THROW(parseTargetSpec("aprilgrid:6x6:40:0.3"), InputError);     // millimetres
  EXPECT_THROW(parseTargetSpec("aprilgrid:6x6:0.04:0.05"), InputError);  // tags touching
  // Trailing text and out-of-range counts are refused, not cut off or thrown as std::out_of_range.
  for (const char* bad : {"aprilgrid:6x6:0.04:0.3garbage", "aprilgrid:6x6:0.04garbage:0.3", "apriltag:36h11:0.048mm",
                          "chessboard:9x6:0.0236 m", "chessboard:99999999999x6:0.02", "aprilgrid:6x123456789012:0.04:0.3"}) {
    EXPECT_THROW(parseTargetSpec(bad), InputError) << bad;
  }
  EXPECT_THROW(TagRenderer(parseTargetSpec("aprilgrid:2x2:0.04:0.30001")), InputError);  // not drawable exactly
}

TEST(AprilGrid, RenderedGridIsDetectedTagByTagAtTheRightCorners) {
  const TargetSpec spec = parseTargetSpec("aprilgrid:6x6:0.04:0.3");
  const TagRenderer renderer(spec);
  AprilTagDetector detector(spec, true);
  const CameraModel cam(800, 1.02, 640, 512, 2e-8, 1280, 1024);
  // Facing the camera, the grid's centre on the optical axis at 0.45 m.
  const Eigen::Vector3d centre = aprilGridCentre(spec);
  const Pose cMo(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitX(), M_PI) * Quaternion::fromAxisAngle(Eigen::Vector3d(1, 1, 0), 0.2),
                 Eigen::Vector3d(0, 0, 0.45));
  const Pose cMo_c = cMo * Pose(Quaternion(), -centre);
  const std::vector<TagDetection> found = detector.detect(renderer.render(cam, cMo_c));
  ASSERT_EQ(found.size(), 36u);
  double sq = 0;
  for (const TagDetection& d : found) {
    const auto corners = aprilGridTagCorners(spec, d.id);
    ASSERT_EQ(corners.size(), 4u) << d.id;
    for (int k = 0; k < 4; ++k) sq += (cam.project(cMo_c.act(corners[static_cast<std::size_t>(k)])) - d.corners[static_cast<std::size_t>(k)]).squaredNorm();
  }
  EXPECT_LT(std::sqrt(sq / (4 * 36)), 0.15);
  // Shifted so that the grid runs off the image: no tag cut by the edge survives with a bad corner.
  const Pose off = Pose(Quaternion(), Eigen::Vector3d(0.22, 0.1, 0)) * cMo_c;
  const std::vector<TagDetection> partial = detector.detect(renderer.render(cam, off));
  ASSERT_GT(partial.size(), 4u);
  ASSERT_LT(partial.size(), 36u);
  for (const TagDetection& d : partial) {
    const auto corners = aprilGridTagCorners(spec, d.id);
    for (int k = 0; k < 4; ++k) EXPECT_LT((cam.project(off.act(corners[static_cast<std::size_t>(k)])) - d.corners[static_cast<std::size_t>(k)]).norm(), 0.6) << d.id;
  }
}

TEST(Renderer, DirectRenderMatchesVispImageSimulator) {
  // The direct ray/plane renderer against the reference path (vpImageSimulator + distortion remap):
  // same image up to interpolation, same detected corners within a few hundredths of a pixel.
  const TargetSpec spec = parseTargetSpec("apriltag:36h11:0.1");
  const TagRenderer renderer(spec, 3);
  AprilTagDetector detector(spec, true);
  std::mt19937_64 rng(77);
  for (const CameraModel& cam : {CameraModel(800, 1.02, 640, 512, 2e-8, 1280, 1024), CameraModel(1000, 0.98, 640, 512, -1e-8, 1280, 1024)}) {
    for (int k = 0; k < 4; ++k) {
      const Pose cMo = randomTagPose(rng, 0.45);
      RenderOptions direct, reference;
      reference.reference_simulator = true;
      const vpImage<unsigned char> a = renderer.render(cam, cMo, direct), b = renderer.render(cam, cMo, reference);
      double diff = 0;
      for (unsigned i = 0; i < a.getSize(); ++i) diff += std::abs(int(a.bitmap[i]) - int(b.bitmap[i]));
      EXPECT_LT(diff / a.getSize(), 0.2);  // gray levels per pixel, over the whole image
      const auto da = detector.detect(a), db = detector.detect(b);
      ASSERT_EQ(da.size(), 1u);
      ASSERT_EQ(db.size(), 1u);
      for (int c = 0; c < 4; ++c) EXPECT_LT((da[0].corners[c] - db[0].corners[c]).norm(), 0.05) << c;
    }
  }
}

TEST(Detector, QuadSigmaKeepsCornersOnNoisyImages) {
  // Segmenting on a blurred copy (quad_sigma 0.8) must not cost corner accuracy: corners are refined
  // on the original image. Noise of 2 gray levels, decimate 2, against the true projection.
  const TargetSpec spec = parseTargetSpec("apriltag:36h11:0.1");
  const TagRenderer renderer(spec, 5);
  AprilTagDetector blurred(spec, true, 2.0, 0.8);
  const CameraModel cam(600, 1.0, 319.5, 239.5, 0.0, 640, 480);
  std::mt19937_64 rng(8);
  double sq = 0;
  int n = 0;
  for (int k = 0; k < 10; ++k) {
    const Pose cMo = randomTagPose(rng, 0.5);
    RenderOptions o;
    o.noise_sigma = 2.0;
    o.seed = static_cast<std::uint64_t>(k);
    const auto found = blurred.detect(renderer.render(cam, cMo, o));
    ASSERT_EQ(found.size(), 1u) << k;
    std::vector<Eigen::Vector2d> truth;
    for (const auto& P : renderer.corners()) truth.push_back(cam.project(cMo.act(P)));
    sq += std::pow(cornerRms(found[0].corners, truth), 2);
    ++n;
  }
  EXPECT_LT(std::sqrt(sq / n), 0.2);
  EXPECT_THROW(AprilTagDetector(spec, true, 2.0, -1.0), InputError);
}

TEST(Renderer, SeededNoiseIsDeterministic) {
  const TargetSpec spec = parseTargetSpec("apriltag:36h11:0.1");
  const TagRenderer renderer(spec, 0);
  const CameraModel cam(600, 1.0, 319.5, 239.5, 0.0, 640, 480);
  const Pose cMo(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitX(), M_PI), Eigen::Vector3d(0, 0, 0.5));
  RenderOptions o;
  o.noise_sigma = 2.0;
  o.seed = 9;
  vpImage<unsigned char> a = renderer.render(cam, cMo, o), b = renderer.render(cam, cMo, o);
  o.seed = 10;
  const vpImage<unsigned char> c = renderer.render(cam, cMo, o);
  EXPECT_TRUE(a == b);
  EXPECT_FALSE(a == c);
  EXPECT_THROW(TagRenderer(spec, 100000), InputError);
  EXPECT_THROW(renderer.render(CameraModel(600, 1.0, 0, 0), cMo), InputError);
}

namespace {
/// The distance between the points where a profile (px along it from its first value) crosses 10 %
/// and 90 % of the way from its first value to its last, linearly interpolated between pixels.
double riseWidth1090(const std::vector<double>& p) {
  const double a = p.front(), b = p.back();
  const auto crossing = [&](double f) {
    const double level = a + f * (b - a);
    for (std::size_t i = 1; i < p.size(); ++i) {
      if ((p[i - 1] - level) * (p[i] - level) <= 0 && p[i] != p[i - 1]) return double(i - 1) + (level - p[i - 1]) / (p[i] - p[i - 1]);
    }
    return double(NAN);
  };
  return std::abs(crossing(0.9) - crossing(0.1));
}

/// Mean gray level of I over [u0, u1) x [v0, v1).
double meanOver(const vpImage<unsigned char>& I, int u0, int v0, int u1, int v1) {
  double sum = 0;
  for (int v = v0; v < v1; ++v)
    for (int u = u0; u < u1; ++u) sum += I[v][u];
  return sum / ((u1 - u0) * (v1 - v0));
}

/// The tag seen square-on (its z against the optical axis) with its centre at (x, y, z) in the camera.
Pose squareOn(double x, double y, double z) { return {Quaternion::fromAxisAngle(Eigen::Vector3d::UnitX(), M_PI), Eigen::Vector3d(x, y, z)}; }
}  // namespace

TEST(MotionBlur, NoMotionIsTheSinglePoseRenderByteForByte) {
  const TargetSpec spec = parseTargetSpec("apriltag:36h11:0.1");
  const TagRenderer renderer(spec, 4);
  std::mt19937_64 rng(91);
  for (const CameraModel& cam : {CameraModel(600, 1.0, 319.5, 239.5, 0.0, 640, 480), CameraModel(800, 1.02, 640, 512, 2e-8, 1280, 1024)}) {
    for (int m = 0; m < 4; ++m) {
      const Pose cMo = randomTagPose(rng, 0.4);
      RenderOptions o;
      o.supersample = 1 + m;
      o.noise_sigma = m == 1 ? 2.0 : 0.0;
      o.blur_sigma_px = m == 2 ? 0.7 : 0.0;
      o.exposure = m == 3 ? 1.2 : 1.0;
      o.reference_simulator = m == 3;
      const vpImage<unsigned char> single = renderer.render(cam, cMo, o);
      EXPECT_TRUE(renderer.render(cam, cMo, cMo, o) == single) << m;
      // An image motion below motion_step_px is one render at the opening pose too.
      const Pose nudged = Pose(Quaternion(), Eigen::Vector3d(0.3 * cMo.t.z() / cam.fx(), 0, 0)) * cMo;
      ASSERT_EQ(renderer.motionSamples(cam, cMo, nudged, o).size(), 1u);
      EXPECT_TRUE(renderer.render(cam, cMo, nudged, o) == single) << m;
    }
  }
}

TEST(MotionBlur, SidewaysMotionSmearsEdgesAlongItOnly) {
  // The tag square-on at 0.35 m moves N px along u during the exposure. Across the black square's
  // left (vertical) edge the row profile becomes a ramp N px wide; a linear ramp rises from 10 % to
  // 90 % over 0.8 of its width, so that rise / 0.8 is the width compared with N. The top
  // (horizontal) edge slides along itself and keeps the static profile. Measured: rise / 0.8 = 4.39 px
  // for N = 4, 8.04 px for N = 8.
  const TargetSpec spec = parseTargetSpec("apriltag:36h11:0.1");
  const TagRenderer renderer(spec, 0);
  const CameraModel cam(600, 1.0, 319.5, 239.5, 0.0, 640, 480);
  const double z = 0.35;
  const vpImage<unsigned char> still = renderer.render(cam, squareOn(0, 0, z));
  const double left = cam.project(Eigen::Vector3d(-0.05, 0, z)).x(), top = cam.project(Eigen::Vector3d(0, -0.05, z)).y();
  // A cell is 21 px here: +-11 px around an edge stays within the white border and the black ring.
  const auto rowProfile = [&](const vpImage<unsigned char>& I) {
    std::vector<double> p;
    for (int u = static_cast<int>(std::lround(left)) - 11; u <= static_cast<int>(std::lround(left)) + 11; ++u) p.push_back(I[239][u]);
    return p;
  };
  const auto columnProfile = [&](const vpImage<unsigned char>& I) {
    std::vector<double> p;
    for (int v = static_cast<int>(std::lround(top)) - 11; v <= static_cast<int>(std::lround(top)) + 11; ++v) p.push_back(I[v][300]);
    return p;
  };
  const double still_row = riseWidth1090(rowProfile(still)), still_column = riseWidth1090(columnProfile(still));
  // Not quite a one-pixel step: the bilinear texture lookup spreads it over one texel, 1.34 px here (1.63 px).
  EXPECT_LT(still_row, 2.0);
  EXPECT_LT(still_column, 2.0);
  for (const double N : {4.0, 8.0}) {
    const double dx = N * z / cam.fx();
    const vpImage<unsigned char> I = renderer.render(cam, squareOn(-0.5 * dx, 0, z), squareOn(0.5 * dx, 0, z));
    EXPECT_NEAR(riseWidth1090(rowProfile(I)) / 0.8, N, 1.0) << "N = " << N;
    EXPECT_NEAR(riseWidth1090(columnProfile(I)), still_column, 0.1) << "N = " << N;
  }
}

TEST(MotionBlur, AverageOfTheSampleRenders) {
  // The blurred frame is the time average of its samples: same mean gray level over the region they
  // cover, to rounding. The samples are evenly spaced, at most motion_step_px apart in the image.
  const TargetSpec spec = parseTargetSpec("apriltag:36h11:0.1");
  const TagRenderer renderer(spec, 2);
  std::mt19937_64 rng(93);
  for (const CameraModel& cam : {CameraModel(600, 1.0, 319.5, 239.5, 0.0, 640, 480), CameraModel(800, 1.02, 640, 512, 2e-8, 1280, 1024)}) {
    const Pose open = randomTagPose(rng, 0.4);
    // 2 mm sideways, 1.5 mm nearer and 1 deg about the tag's normal: 3-6 px of image motion.
    const Pose close = Pose(Quaternion(), Eigen::Vector3d(0.002, -0.001, -0.0015)) * open * Pose(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitZ(), 0.0175), Eigen::Vector3d::Zero());
    RenderOptions o;
    const std::vector<Pose> samples = renderer.motionSamples(cam, open, close, o);
    ASSERT_GE(samples.size(), 7u);
    ASSERT_LT(samples.size(), 16u);  // not capped: the spacing below holds
    EXPECT_EQ(distance(samples.front(), open).translation_m, 0.0);
    EXPECT_EQ(distance(samples.back(), close).translation_m, 0.0);
    for (std::size_t k = 1; k < samples.size(); ++k) {
      for (const Eigen::Vector3d& P : renderer.corners()) {
        EXPECT_LT((cam.project(samples[k].act(P)) - cam.project(samples[k - 1].act(P))).norm(), o.motion_step_px + 1e-9);
      }
    }
    int u0 = cam.width(), v0 = cam.height(), u1 = 0, v1 = 0;
    std::vector<vpImage<unsigned char>> renders;
    renders.reserve(samples.size());
    for (const Pose& p : samples) {
      renders.push_back(renderer.render(cam, p, o));
      const vpImage<unsigned char>& I = renders.back();
      for (int v = 0; v < cam.height(); ++v)
        for (int u = 0; u < cam.width(); ++u)
          if (I[v][u] != o.background) u0 = std::min(u0, u), v0 = std::min(v0, v), u1 = std::max(u1, u + 1), v1 = std::max(v1, v + 1);
    }
    ASSERT_GT(u1, u0);
    // The plain mean of the sample renders, and the trapezoid-weighted one the renderer computes.
    double mean_of_samples = 0, trapezoid = 0;
    for (std::size_t k = 0; k < renders.size(); ++k) {
      const double m = meanOver(renders[k], u0, v0, u1, v1);
      mean_of_samples += m / static_cast<double>(renders.size());
      trapezoid += (k == 0 || k + 1 == renders.size() ? 0.5 : 1.0) * m / static_cast<double>(renders.size() - 1);
    }
    vpImage<unsigned char> blurred = renderer.render(cam, open, close, o);  // not const: vpImage::operator== is not
    EXPECT_NEAR(meanOver(blurred, u0, v0, u1, v1), mean_of_samples, 0.5);
    EXPECT_NEAR(meanOver(blurred, u0, v0, u1, v1), trapezoid, 0.05);
    EXPECT_FALSE(blurred == renders.front());
    // The reference path averages vpImageSimulator renders of the same samples: the same image up to
    // interpolation, as for a single pose.
    RenderOptions reference = o;
    reference.reference_simulator = true;
    const vpImage<unsigned char> b = renderer.render(cam, open, close, reference);
    double diff = 0;
    for (unsigned i = 0; i < b.getSize(); ++i) diff += std::abs(int(blurred.bitmap[i]) - int(b.bitmap[i]));
    vpImage<unsigned char> single = renderer.render(cam, open, o);
    const vpImage<unsigned char> single_reference = renderer.render(cam, open, reference);
    double single_diff = 0;
    for (unsigned i = 0; i < b.getSize(); ++i) single_diff += std::abs(int(single.bitmap[i]) - int(single_reference.bitmap[i]));
    // Per pixel of the whole frame, so the figure grows with the tag's share of it (0.28 at 640x480).
    EXPECT_LT(diff / b.getSize(), single_diff / b.getSize() + 0.02);
    EXPECT_LT(single_diff / b.getSize(), 0.3);
  }
}

TEST(MotionBlur, DetectorFindsTheMidExposureCorners) {
  // A blur of 3 px, symmetric in time: the detected corners are the mid-exposure pose's projections.
  const TargetSpec spec = parseTargetSpec("apriltag:36h11:0.1");
  const TagRenderer renderer(spec, 6);
  AprilTagDetector detector(spec, true);
  const CameraModel cam(600, 1.0, 319.5, 239.5, 0.0, 640, 480);
  std::mt19937_64 rng(94);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  double worst = 0;
  for (int k = 0; k < 8; ++k) {
    const Pose open = randomTagPose(rng, 0.5);
    Pose close, mid;
    if (k % 2 == 0) {  // sideways, in a random direction of the image plane
      const double a = angle(rng), step = 3.0 * open.t.z() / cam.fx();
      const Pose shift(Quaternion(), step * Eigen::Vector3d(std::cos(a), std::sin(a), 0));
      close = shift * open;
      mid = Pose(Quaternion(), 0.5 * shift.t) * open;
    } else {  // turning about the tag's normal: its texture corners (0.088 m from the centre) move 3 px
      const double alpha = 3.0 * open.t.z() / (cam.fx() * 0.0625 * std::sqrt(2.0));
      close = open * Pose(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitZ(), alpha), Eigen::Vector3d::Zero());
      mid = open * Pose(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitZ(), 0.5 * alpha), Eigen::Vector3d::Zero());
    }
    const auto found = detector.detect(renderer.render(cam, open, close));
    ASSERT_EQ(found.size(), 1u) << k;
    EXPECT_EQ(found[0].id, 6);
    for (std::size_t c = 0; c < found[0].corners.size(); ++c) {
      const double e = (found[0].corners[c] - cam.project(mid.act(found[0].object[c]))).norm();
      EXPECT_LT(e, 0.5) << k << " corner " << c;
      worst = std::max(worst, e);
    }
  }
  RecordProperty("worst_corner_error_px", std::to_string(worst));
}

TEST(MotionBlur, SamplesTurnedAwayOrBehindTheCameraAreBackground) {
  // A tag that turns its back to the camera during the exposure, or ends it behind the camera: the
  // samples that cannot be seen count as background in the average, the others as drawn. The second
  // motion has a sample with the camera centre in the tag plane (z = 3e-17 m), which drew a white frame.
  const TagRenderer renderer(parseTargetSpec("apriltag:36h11:0.1"), 1);
  const CameraModel cam(800, 1.02, 640, 512, 2e-8, 1280, 1024);
  const Pose open = squareOn(0.02, 0, 0.4);
  for (const Pose& close : {open * Pose(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitY(), 2.5), Eigen::Vector3d::Zero()),
                            squareOn(0.02, 0, -0.2)}) {
    // Pixel by pixel: without supersampling the sample renders are the values averaged, so the frame
    // is their trapezoid average rounded once (0.5), give or take one sample's value flipped at a
    // rounding boundary by the texel arithmetic (1/15). Not the mean over the frame: large uniform
    // areas share one rounding error, up to 0.15 gray level here.
    RenderOptions o;
    o.supersample = 1;
    const std::vector<Pose> samples = renderer.motionSamples(cam, open, close, o);
    ASSERT_EQ(samples.size(), 16u);  // capped (the second: the closing corners do not project)
    std::vector<double> weighted(1280 * 1024, 0.0);
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const vpImage<unsigned char> S = renderer.render(cam, samples[k], o);
      for (unsigned i = 0; i < S.getSize(); ++i) weighted[i] += (k == 0 || k + 1 == samples.size() ? 0.5 : 1.0) * S.bitmap[i] / 15.0;
    }
    vpImage<unsigned char> I = renderer.render(cam, open, close, o);
    double worst = 0;
    for (unsigned i = 0; i < I.getSize(); ++i) worst = std::max(worst, std::abs(I.bitmap[i] - weighted[i]));
    EXPECT_LE(worst, 0.5 + 1.0 / 15 + 1e-9);
    // The visible part of the exposure is drawn (a tag averages about the background's gray: count).
    unsigned drawn = 0;
    for (unsigned i = 0; i < I.getSize(); ++i) drawn += I.bitmap[i] != 128;
    EXPECT_GT(drawn, 10000u);
  }
}

TEST(MotionBlur, BadMotionOptionsAreRefusedByName) {
  const TagRenderer renderer(parseTargetSpec("apriltag:36h11:0.1"), 0);
  const CameraModel cam(600, 1.0, 319.5, 239.5, 0.0, 640, 480);
  const Pose a = squareOn(0, 0, 0.4), b = squareOn(0.0101, 0, 0.4);  // 15.15 px to the right
  const auto refusedNaming = [&](const RenderOptions& o, const std::string& field) {
    try {
      renderer.render(cam, a, b, o);
    } catch (const InputError& e) {
      return std::string(e.what()).find(field) != std::string::npos;
    }
    return false;
  };
  for (const double step : {0.0, -0.5, double(NAN), double(INFINITY)}) {
    RenderOptions o;
    o.motion_step_px = step;
    EXPECT_TRUE(refusedNaming(o, "motion_step_px")) << step;
    EXPECT_THROW(renderer.motionSamples(cam, a, a, o), InputError) << step;
  }
  for (const int max : {0, -3, 65}) {
    RenderOptions o;
    o.motion_samples_max = max;
    EXPECT_TRUE(refusedNaming(o, "motion_samples_max")) << max;
  }
  // The bounds themselves are fine: one sample is the opening pose's render.
  RenderOptions one;
  one.motion_samples_max = 1;
  EXPECT_TRUE(renderer.render(cam, a, b, one) == renderer.render(cam, a, one));
  RenderOptions many;
  many.motion_samples_max = 64;
  EXPECT_EQ(renderer.motionSamples(cam, a, b, many).size(), 32u);  // ceil(15.15 / 0.5) + 1
  EXPECT_EQ(renderer.motionSamples(cam, a, b).size(), 16u);        // the default cap
}

TEST(StereoTagPose, AtLeastThreeTimesBetterThanViSPsMonocularPose) {
  // issue 5: stereo tag-pose translation error at 0.5 m <= 1/3 of monocular getPose's.
  const TargetSpec spec = parseTargetSpec("apriltag:36h11:0.1");
  const TagRenderer renderer(spec, 3);
  const CameraModel c1(600, 1.0, 319.5, 239.5, 0.0, 640, 480), c2(650, 1.0, 321, 241, 0.0, 640, 480);
  const Pose c2Mc1(Quaternion::fromEulerXYZ({0.0, 0.2, 0.0}), Eigen::Vector3d(-0.12, 0.0, 0.01));
  const StereoRig rig(c1, c2, c2Mc1);
  std::mt19937_64 rng(52);
  AprilTagDetector detector(spec, true);
  TargetFinder visp_finder(spec, true);
  double visp_mono = 0, asv_mono = 0, stereo = 0;
  for (int k = 0; k < 20; ++k) {
    const Pose c1Mo = randomTagPose(rng, 0.5);
    const vpImage<unsigned char> I1 = renderer.render(c1, c1Mo), I2 = renderer.render(c2, c2Mc1 * c1Mo);
    const auto d1 = detector.detect(I1), d2 = detector.detect(I2);
    ASSERT_FALSE(d1.empty());
    ASSERT_FALSE(d2.empty());
    const auto vm = visp_finder.find(I1, c1.toVisp());
    ASSERT_TRUE(vm.has_value());
    visp_mono += (vm->cMo.t - c1Mo.t).norm();
    asv_mono += (estimateTargetPose(d1[0].object, d1[0].corners, c1.toVisp()).cMo.t - c1Mo.t).norm();
    const StereoTargetPose s = stereoTargetPose(rig, d1[0].object, d1[0].corners, d2[0].corners);
    EXPECT_EQ(s.points_used, 4u);
    EXPECT_LT(distance(s.c1Mo, c1Mo).rotation_rad, 0.5 * M_PI / 180.0);  // the renderer's tag frame is ViSP's
    stereo += (s.c1Mo.t - c1Mo.t).norm();
  }
  EXPECT_LE(stereo, visp_mono / 3.0) << "stereo " << stereo / 20 * 1e3 << " mm, ViSP mono " << visp_mono / 20 * 1e3 << " mm";
  EXPECT_LT(stereo, asv_mono);
}

TEST(AbsoluteOrientation, ExactAndDegenerate) {
  std::mt19937_64 rng(53);
  const Pose bMa = test::randomPose(rng);
  std::vector<Eigen::Vector3d> a, b;
  for (int i = 0; i < 6; ++i) {
    a.push_back(test::randomUnitVector(rng));
    b.push_back(bMa.act(a.back()));
  }
  const AbsoluteOrientation r = absoluteOrientation(a, b);
  EXPECT_LT(distance(r.bMa, bMa).rotation_rad, 1e-12);
  EXPECT_LT(distance(r.bMa, bMa).translation_m, 1e-12);
  EXPECT_THROW(absoluteOrientation({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}), DegenerateError);
  EXPECT_THROW(absoluteOrientation({{0, 0, 0}}, {{0, 0, 0}}), InputError);
}

// ---- the realistic scene (vision/scene.h) ------------------------------------------------------

namespace {
const CameraModel kSceneCamera(800, 1.02, 640, 512, 2e-8, 1280, 1024);

/// A Brown-Conrady lens of a common 6 mm lens's size (k1 = -0.08, k2 = 0.02, tangential terms) on
/// the scene's 1280 x 1024 camera: 10-40 px between the lens's image and a pinhole's off the axis.
/// (A stronger lens bends a tag's edges enough that the detector's corners, intersections of
/// straight lines fitted to them, leave the true corners: that is the detector, not the image.)
CameraModel lensSceneCamera() {
  Eigen::VectorXd c(5);
  c << -0.08, 0.02, 5e-4, -3e-4, 0.0;
  return CameraModel(800, 1.02, 641.5, 509.0, LensDistortion(DistortionModel::BrownConrady, c), 1280, 1024);
}

SceneOptions tableScene() {
  SceneOptions o;
  o.photos = loadScenePhotos({test::datasetPath("visp-3.7-franka-eye-in-hand/franka_image-3.png"),
                              test::datasetPath("visp-3.7-franka-eye-to-hand/franka_image-2.png")});
  o.mosaic_cols = 2;
  o.gradient_per_m = 1.5;
  o.gradient_direction_rad = 0.4;
  o.vignetting = 0.5;
  o.exposure_amplitude = 0.2;
  o.distractors = {SceneTag{5, 0.06, Eigen::Vector2d(0.16, 0.05), 0.3}, SceneTag{0, 0.05, Eigen::Vector2d(-0.06, -0.15), -0.5}};
  return o;
}

// Camera 0.4 m above the tag, tilted a little, the tag left of the centre.
Pose sceneView() { return Pose(Quaternion::fromAxisAngle(Eigen::Vector3d(1, 0.3, 0).normalized(), M_PI - 0.2), Eigen::Vector3d(-0.03, 0.02, 0.4)); }

// Order-free: the largest distance from a detected corner to the nearest of `truth`.
double worstCorner(const std::vector<Eigen::Vector2d>& found, const std::vector<Eigen::Vector2d>& truth) {
  double worst = 0;
  for (const Eigen::Vector2d& c : found) {
    double best = INFINITY;
    for (const Eigen::Vector2d& t : truth) best = std::min(best, (c - t).norm());
    worst = std::max(worst, best);
  }
  return worst;
}
}  // namespace

TEST(Scene, ARegionIsTheWholeImagesPixelsByteForByte) {
  const SceneRenderer scene(kSceneCamera, 0, 0.1, tableScene());
  SceneFrame f;
  f.cMo = {sceneView()};
  f.time_s = 0.7;
  f.seed = 12;
  f.noise_sigma = 2.0;
  const vpImage<unsigned char> whole = scene.render(f);
  vpImage<unsigned char> part;
  scene.render(f, 1, 301, 207, 777, 650, part);
  ASSERT_EQ(part.getWidth(), whole.getWidth());
  int differ = 0, drawn = 0;
  for (int v = 0; v < 1024; ++v) {
    for (int u = 0; u < 1280; ++u) {
      const bool inside = u >= 301 && u < 777 && v >= 207 && v < 650;
      if (inside) differ += part[v][u] != whole[v][u];
      else drawn += part[v][u] != 0;
    }
  }
  EXPECT_EQ(differ, 0);
  EXPECT_EQ(drawn, 0);  // outside the region nothing is drawn
  // With optical blur the region is drawn with the kernel's margin: the same to rounding.
  f.blur_sigma_px = 1.5;
  const vpImage<unsigned char> blurred = scene.render(f);
  scene.render(f, 1, 301, 207, 777, 650, part);
  int worst = 0;
  for (int v = 207; v < 650; ++v)
    for (int u = 301; u < 777; ++u) worst = std::max(worst, std::abs(int(part[v][u]) - int(blurred[v][u])));
  EXPECT_LE(worst, 1);
  // Another seed, other noise; the same seed, the same image.
  SceneFrame g = f;
  g.seed = 13;
  EXPECT_NE(scene.render(g)[500][600], 0);  // drawn
  int changed = 0;
  const vpImage<unsigned char> other = scene.render(g);
  for (unsigned i = 0; i < other.getSize(); ++i) changed += other.bitmap[i] != blurred.bitmap[i];
  EXPECT_GT(changed, 100000);
  const vpImage<unsigned char> again = scene.render(f);
  for (unsigned i = 0; i < again.getSize(); ++i) ASSERT_EQ(again.bitmap[i], blurred.bitmap[i]);
}

TEST(Scene, APixelSetIsTheWholeImagesPixelsByteForByte) {
  const SceneRenderer scene(kSceneCamera, 0, 0.1, tableScene());
  SceneFrame f;
  f.time_s = 1.3;
  f.seed = 29;
  f.noise_sigma = 1.5;
  // Without and with motion blur (three pose samples): a pixel needs no neighbour either way.
  for (const std::vector<Pose>& poses :
       {std::vector<Pose>{sceneView()}, std::vector<Pose>{sceneView(), sceneView() * Pose(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitZ(), 0.02), Eigen::Vector3d(0.004, 0, 0)),
                                                          sceneView() * Pose(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitZ(), 0.04), Eigen::Vector3d(0.008, 0, 0))}}) {
    f.cMo = poses;
    const vpImage<unsigned char> whole = scene.render(f);
    // A set reaching past the image's left and top edges: a grid, a tilted quadrilateral, blocks.
    PixelMask mask;
    mask.reset(-37, -21, 700, 600);
    mask.addGrid(3, 5, 4);
    mask.addConvex({Eigen::Vector2d(120.3, 80.7), Eigen::Vector2d(410.2, 140.1), Eigen::Vector2d(380.9, 470.4), Eigen::Vector2d(90.6, 400.2)});
    mask.addRect(-50, 300, 20, 310);
    mask.addRect(600, 500, 700, 590);
    const std::size_t in_set = mask.count();
    ASSERT_GT(in_set, 40000u);
    vpImage<unsigned char> part;
    scene.renderPixels(f, mask, part);
    ASSERT_EQ(part.getWidth(), 1280u);
    std::size_t differ = 0, drawn_outside = 0, compared = 0;
    for (int v = 0; v < 1024; ++v) {
      for (int u = 0; u < 1280; ++u) {
        const int mu = u - mask.x0, mv = v - mask.y0;
        const bool inside = mu >= 0 && mv >= 0 && mu < mask.width && mv < mask.height && mask.on[static_cast<std::size_t>(mv * mask.width + mu)];
        if (inside) {
          ++compared;
          differ += part[v][u] != whole[v][u];
        } else {
          drawn_outside += part[v][u] != 0;
        }
      }
    }
    EXPECT_EQ(differ, 0u);
    EXPECT_EQ(drawn_outside, 0u);
    EXPECT_GT(compared, 30000u);  // the set's pixels inside the image
  }
  // A mask's convex fill takes exactly the pixels whose centres are inside: a 10 x 4 box (rows
  // 10-13, columns 5-14), then a diamond of centre (20, 20) and half-diagonal 3.2 (25 pixels).
  PixelMask box;
  box.reset(0, 0, 40, 40);
  box.addConvex({Eigen::Vector2d(4.5, 9.6), Eigen::Vector2d(14.5, 9.6), Eigen::Vector2d(14.5, 13.3), Eigen::Vector2d(4.5, 13.3)});
  EXPECT_EQ(box.count(), 40u);
  EXPECT_TRUE(box.on[10 * 40 + 5] && box.on[13 * 40 + 14] && !box.on[9 * 40 + 5] && !box.on[10 * 40 + 4] && !box.on[14 * 40 + 5]);
  box.reset(0, 0, 40, 40);
  box.addConvex({Eigen::Vector2d(20, 16.8), Eigen::Vector2d(23.2, 20), Eigen::Vector2d(20, 23.2), Eigen::Vector2d(16.8, 20)});
  std::size_t diamond = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x) diamond += std::abs(x - 20) + std::abs(y - 20) <= 3;
  EXPECT_EQ(box.count(), diamond);
  EXPECT_EQ(diamond, 25u);
  // Clipped without overflow: row 5 whole, and row 6 at the apex only (its centre on the vertex).
  box.addConvex({Eigen::Vector2d(-1e300, 5), Eigen::Vector2d(1e300, 5), Eigen::Vector2d(0, 6)});
  EXPECT_EQ(box.count(), diamond + 41);
  // What a pixel set cannot draw is refused by name.
  PixelMask mask;
  mask.reset(0, 0, 10, 10);
  vpImage<unsigned char> out;
  f.cMo = {sceneView()};
  SceneFrame blurred = f;
  blurred.blur_sigma_px = 1.0;
  EXPECT_THROW(scene.renderPixels(blurred, mask, out), InputError);
  SceneFrame super = f;
  super.supersample = 2;
  EXPECT_THROW(scene.renderPixels(super, mask, out), InputError);
  mask.on.pop_back();
  EXPECT_THROW(scene.renderPixels(f, mask, out), InputError);
  EXPECT_THROW(mask.reset(0, 0, -1, 3), InputError);
  EXPECT_THROW(mask.addGrid(0, 0, 0), InputError);
}

TEST(PixelMask, AGridIsEveryStepthPixelWhereverTheMaskStarts) {
  // Against the definition, pixel by pixel: (x - gx) and (y - gy) multiples of the step, for masks
  // that start before, at and after the grid's origin.
  for (const Eigen::Vector2i& origin : {Eigen::Vector2i(-37, -21), Eigen::Vector2i(3, 5), Eigen::Vector2i(250, 150)}) {
    PixelMask mask;
    mask.reset(origin.x(), origin.y(), 41, 23);
    mask.addGrid(3, 5, 4);
    std::size_t expected = 0;
    for (int y = origin.y(); y < origin.y() + 23; ++y) {
      for (int x = origin.x(); x < origin.x() + 41; ++x) {
        const bool on_grid = ((x - 3) % 4 + 4) % 4 == 0 && ((y - 5) % 4 + 4) % 4 == 0;
        expected += on_grid;
        EXPECT_EQ(mask.on[static_cast<std::size_t>((y - origin.y()) * 41 + (x - origin.x()))] != 0, on_grid) << x << ", " << y;
      }
    }
    EXPECT_EQ(mask.count(), expected);
  }
}

TEST(Scene, TheDetectorReadsNoPixelOutsideTheAprilTagReadSet) {
  // The camera loop draws a tracked tag's region as addAprilTagReads' pixels plus the decimated grid.
  // Here every other pixel is random garbage, and the corners predicted are the true detection's
  // moved by up to 90% of the slack in random directions: the target's detection must still be the
  // whole image's, bit for bit, at every decimation, distance and tilt.
  const SceneRenderer scene(kSceneCamera, 0, 0.1, tableScene());
  const TargetSpec spec = parseTargetSpec("apriltag:36h11:0.1");
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::uniform_int_distribution<int> byte(0, 255);
  int compared = 0;
  for (int view = 0; view < 10; ++view) {
    const double dist = 0.3 + 0.06 * view;
    const Eigen::Vector3d tilt_axis(uni(rng), uni(rng), 0);
    const Pose cMo = Pose(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitX(), M_PI), Eigen::Vector3d(0.05 * uni(rng), 0.05 * uni(rng), dist)) *
                     Pose(Quaternion::fromAxisAngle(tilt_axis.normalized(), 0.45 * std::abs(uni(rng))) * Quaternion::fromAxisAngle(Eigen::Vector3d::UnitZ(), 3 * uni(rng)),
                          Eigen::Vector3d::Zero());
    SceneFrame f;
    f.cMo = {cMo};
    f.noise_sigma = 1.0;
    f.seed = static_cast<std::uint64_t>(40 + view);
    f.time_s = 0.1 * view;
    const vpImage<unsigned char> whole = scene.render(f);
    Eigen::AlignedBox2d box;
    for (const Eigen::Vector2d& l : {Eigen::Vector2d(-0.05, -0.05), Eigen::Vector2d(0.05, -0.05), Eigen::Vector2d(0.05, 0.05), Eigen::Vector2d(-0.05, 0.05)}) {
      Eigen::Vector2d uv;
      ASSERT_TRUE(kSceneCamera.project(cMo.act(Eigen::Vector3d(l.x(), l.y(), 0)), uv));
      box.extend(uv);
    }
    const int x0 = std::max(0, static_cast<int>(box.min().x() - 0.25 * box.sizes().x() - 24)) / 8 * 8;
    const int y0 = std::max(0, static_cast<int>(box.min().y() - 0.25 * box.sizes().y() - 24)) / 8 * 8;
    const int x1 = std::min(1280, static_cast<int>(box.max().x() + 0.25 * box.sizes().x() + 25));
    const int y1 = std::min(1024, static_cast<int>(box.max().y() + 0.25 * box.sizes().y() + 25));
    for (int dec = 1; dec <= 4; ++dec) {
      AprilTagDetector detector(spec, true, dec);
      const std::vector<TagDetection> ref = detector.detect(whole, x0, y0, x1, y1);
      const auto target = std::find_if(ref.begin(), ref.end(), [](const TagDetection& d) { return d.id == 0; });
      if (target == ref.end()) continue;
      const double slack = 2.0;
      std::vector<Eigen::Vector2d> predicted = target->corners;
      for (Eigen::Vector2d& c : predicted) {
        const double a = M_PI * uni(rng);
        c += 0.9 * slack * Eigen::Vector2d(std::cos(a), std::sin(a));
      }
      PixelMask mask;
      mask.reset(x0, y0, x1 - x0, y1 - y0);
      mask.addGrid(x0, y0, dec);
      ASSERT_TRUE(addAprilTagReads(mask, predicted, dec, slack));
      vpImage<unsigned char> garbage(1024, 1280);
      for (unsigned i = 0; i < garbage.getSize(); ++i) garbage.bitmap[i] = static_cast<unsigned char>(byte(rng));
      scene.renderPixels(f, mask, garbage);
      const std::vector<TagDetection> got = detector.detect(garbage, x0, y0, x1, y1);
      const auto same = std::find_if(got.begin(), got.end(), [](const TagDetection& d) { return d.id == 0; });
      ASSERT_NE(same, got.end()) << "view " << view << " decimation " << dec;
      for (std::size_t c = 0; c < 4; ++c) EXPECT_EQ(same->corners[c], target->corners[c]) << "view " << view << " decimation " << dec << " corner " << c;
      // The set is what makes it cheap: well under the region's pixels for a large tag.
      if (dec >= 3) {
        EXPECT_LT(static_cast<double>(mask.count()), 0.6 * (x1 - x0) * (y1 - y0)) << "view " << view;
      }
      ++compared;
    }
  }
  EXPECT_GE(compared, 32);
  // A degenerate quad is refused.
  PixelMask mask;
  mask.reset(0, 0, 100, 100);
  EXPECT_FALSE(addAprilTagReads(mask, {Eigen::Vector2d(10, 10), Eigen::Vector2d(10.2, 10), Eigen::Vector2d(30, 30), Eigen::Vector2d(10, 30)}, 2, 2.0));
  EXPECT_THROW(addAprilTagReads(mask, {Eigen::Vector2d(10, 10)}, 2, 2.0), InputError);
}

TEST(Scene, WithoutBackgroundAndLightingItIsTagRenderersImage) {
  // An independent formulation: TagRenderer (bilinear on the same texture, the tag on a uniform
  // field) gives the same pixels to rounding.
  SceneOptions plain;
  plain.background_gray = 128;
  const SceneRenderer scene(kSceneCamera, 7, 0.1, plain);
  const TagRenderer tag(parseTargetSpec("apriltag:36h11:0.1"), 7);
  RenderOptions ro;
  ro.supersample = 1;
  SceneFrame f;
  f.cMo = {sceneView()};
  const vpImage<unsigned char> a = scene.render(f), b = tag.render(kSceneCamera, sceneView(), ro);
  int worst = 0, differ = 0;
  for (unsigned i = 0; i < a.getSize(); ++i) {
    const int d = std::abs(int(a.bitmap[i]) - int(b.bitmap[i]));
    worst = std::max(worst, d);
    differ += d > 0;
  }
  EXPECT_LE(worst, 1);
  EXPECT_LT(differ, 200);  // of 1.3 Mpx: only where a texel value rounds the other way
}

TEST(Scene, BinnedImageIsTheBlockAverage) {
  SceneOptions o = tableScene();
  const SceneRenderer scene(kSceneCamera, 0, 0.1, o);
  SceneFrame f;
  f.cMo = {sceneView()};
  const vpImage<unsigned char> full = scene.render(f, 1);
  f.supersample = 2;
  const vpImage<unsigned char> binned = scene.render(f, 2);
  ASSERT_EQ(binned.getWidth(), 640u);
  ASSERT_EQ(binned.getHeight(), 512u);
  int off = 0, compared = 0;
  for (int v = 0; v < 512; ++v) {
    for (int u = 0; u < 640; ++u) {
      const int px[4] = {full[2 * v][2 * u], full[2 * v][2 * u + 1], full[2 * v + 1][2 * u], full[2 * v + 1][2 * u + 1]};
      // A saturated pixel clips what binning averages unclipped: those blocks are not comparable.
      if (std::any_of(px, px + 4, [](int p) { return p == 0 || p == 255; })) continue;
      ++compared;
      const double mean = 0.25 * (px[0] + px[1] + px[2] + px[3]);
      // The four pixels' rounding, and the vignetting taken at the block's centre.
      off += std::abs(mean - binned[v][u]) > 1.5;
    }
  }
  EXPECT_GT(compared, 250000);
  EXPECT_EQ(off, 0) << "blocks off by more than 1.5 gray levels, of " << compared;
}

TEST(Scene, TargetAndDistractorsAreDetectedWhereTheyAre) {
  // The paper's camera and a lens camera (the scene drawn through the lens's inverse): every tag
  // is found at its projection through the camera's own model (the target, id 5, and the small
  // id 0); through the lens, none where a pinhole would image it.
  const CameraModel pinhole(800, 1.02, 641.5, 509.0, 0.0, 1280, 1024);
  for (const CameraModel& cam : {kSceneCamera, lensSceneCamera()}) {
    const SceneRenderer scene(cam, 0, 0.1, tableScene());
    SceneFrame f;
    f.cMo = {sceneView()};
    f.noise_sigma = 1.0;
    f.time_s = 1.1;
    const vpImage<unsigned char> I = scene.render(f);
    AprilTagDetector detector(parseTargetSpec("apriltag:36h11:0.1"), true, 2.0);
    const std::vector<TagDetection> found = detector.detect(I);
    const std::vector<std::vector<Eigen::Vector3d>> corners = scene.tagCorners();
    ASSERT_EQ(corners.size(), 3u);
    std::vector<int> matched(3, 0);
    double pinhole_worst = 0;
    for (const TagDetection& d : found) {
      for (std::size_t t = 0; t < corners.size(); ++t) {
        std::vector<Eigen::Vector2d> truth, flat;
        for (const Eigen::Vector3d& P : corners[t]) {
          truth.push_back(cam.project(sceneView().act(P)));
          flat.push_back(pinhole.project(sceneView().act(P)));
        }
        pinhole_worst = std::max(pinhole_worst, worstCorner(d.corners, flat));
        if (worstCorner(d.corners, truth) < 0.5) {
          ++matched[t];
          EXPECT_EQ(d.id, t == 1 ? 5 : 0);
        }
      }
    }
    EXPECT_EQ(matched, std::vector<int>({1, 1, 1})) << toString(cam.distortionModel());
    EXPECT_EQ(found.size(), 3u) << "a detection that is none of the tags drawn";
    if (cam.hasLens()) {
      EXPECT_GT(pinhole_worst, 5.0);  // the pinhole's corners are pixels away
    }
  }
}

TEST(Scene, BadOptionsAreRefusedByName) {
  const auto refused = [](const SceneOptions& o, const std::string& what) {
    try {
      checkSceneOptions(o);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  // The value as written, to the digit that breaks the bound (not to_string's "-1.000000").
  const auto message = [](const SceneOptions& o) {
    try {
      checkSceneOptions(o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  SceneOptions o;
  o.texel_m = -1;
  EXPECT_EQ(message(o), "scene: texel size must be a length > 0 (m), got -1");
  o = SceneOptions();
  o.vignetting = 1.0000001;
  EXPECT_EQ(message(o), "scene: vignetting must be in [0, 1], got 1.0000001");
  o = SceneOptions();
  o.vignetting = NAN;
  refused(o, "vignetting");
  o = SceneOptions();
  o.exposure_amplitude = 1.0;
  refused(o, "exposure_amplitude");
  o = SceneOptions();
  o.distractors = {SceneTag{600, 0.05, Eigen::Vector2d(0.2, 0), 0}};
  EXPECT_EQ(message(o), "scene: distractor 1 id must be a tag36h11 id 0..586, got 600");
  o.distractors = {SceneTag{1, 0.0, Eigen::Vector2d(0.2, 0), 0}};
  refused(o, "distractor 1 size_m");
  o = SceneOptions();
  o.photos = {vpImage<unsigned char>(10, 10, 0), vpImage<unsigned char>(10, 12, 0)};
  refused(o, "one size");
  EXPECT_THROW(loadScenePhotos({"/nonexistent/photo.png"}), InputError);
  try {
    loadScenePhotos({"/nonexistent/photo.png"});
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/photo.png"), std::string::npos);
  }
  const SceneRenderer scene(kSceneCamera, 0, 0.1, SceneOptions());
  SceneFrame f;
  EXPECT_THROW(scene.render(f), InputError);  // no pose
  f.cMo = {sceneView()};
  f.supersample = 5;
  EXPECT_THROW(scene.render(f), InputError);
  f.supersample = 1;
  EXPECT_THROW(scene.render(f, 9), InputError);
  EXPECT_THROW(SceneRenderer(CameraModel(800, 1, 640, 512, 0, 0, 0), 0, 0.1, SceneOptions()), InputError);
}

TEST(TargetPoseLens, RecoversThePoseThroughABrownConradyLens) {
  // Corners projected through a strong lens (k1 = -0.36, k2 = 0.18): the CameraModel form of
  // estimateTargetPose recovers the pose exactly, where ignoring the lens would not.
  Eigen::VectorXd c(5);
  c << -0.36, 0.18, 1e-3, -5e-4, 0.0;
  const CameraModel cam(400.0, 1.01, 322.0, 241.0, LensDistortion(DistortionModel::BrownConrady, c), 640, 480);
  const std::vector<Eigen::Vector3d> board = chessboardPoints(parseTargetSpec("chessboard:9x6:0.030"));
  const Pose cMo(Quaternion::fromAxisAngle(Eigen::Vector3d(1, 0.3, 0).normalized(), 0.4), {-0.12, -0.07, 0.30});  // the board fills the image
  std::vector<Eigen::Vector2d> px;
  for (const Eigen::Vector3d& X : board) px.push_back(cam.project(cMo.act(X)));
  const TargetPose p = estimateTargetPose(board, px, cam);
  EXPECT_LT(distance(p.cMo, cMo).translation_m, 1e-9);
  EXPECT_LT(distance(p.cMo, cMo).rotation_rad, 1e-9);
  EXPECT_LT(p.reprojection_rms_px, 1e-6);
  const TargetPose pinhole = estimateTargetPose(board, px, CameraModel(400.0, 1.01, 322.0, 241.0, 0.0, 640, 480));
  EXPECT_GT(pinhole.reprojection_rms_px, 1.0);
}

// ---- lens-model cameras in both renderers --------------------------------------------------------


TEST(RendererLens, OpenCvsUndistortionOfTheRenderIsThePinholeImage) {
  // An independent formulation of the lens: OpenCV's undistortion map (initUndistortRectifyMap with
  // the same K and coefficients) turns the image drawn through a strong lens (k1 = -0.30) back into
  // the pinhole camera's, where the detector finds the tag at its pinhole projection. Drawn straight,
  // the same corners are pixels away from the pinhole's (the lens was drawn).
  Eigen::VectorXd c(5);
  c << -0.30, 0.12, 8e-4, -6e-4, 0.0;
  const CameraModel cam(800, 1.02, 641.5, 509.0, LensDistortion(DistortionModel::BrownConrady, c), 1280, 1024);
  const CameraModel pinhole(800, 1.02, 641.5, 509.0, 0.0, 1280, 1024);
  const cv::Matx33d K(cam.fx(), 0, cam.u0(), 0, cam.fy(), cam.v0(), 0, 0, 1);
  cv::Mat map1, map2;
  cv::initUndistortRectifyMap(K, std::vector<double>(c.data(), c.data() + 5), cv::Mat(), K, cv::Size(1280, 1024), CV_32FC1, map1, map2);
  const TargetSpec spec = parseTargetSpec("apriltag:36h11:0.1");
  const TagRenderer renderer(spec, 7);
  AprilTagDetector detector(spec, true);
  std::mt19937_64 rng(52);
  double sum2 = 0, drawn_worst = 0;
  const int n = 8;
  for (int k = 0; k < n; ++k) {
    Pose cMo = randomTagPose(rng, 0.45);
    cMo.t.x() += k % 2 ? 0.12 : -0.12;  // off the axis, where the lens bends most
    const vpImage<unsigned char> I = renderer.render(cam, cMo);
    cv::Mat drawn(1024, 1280, CV_8UC1, I.bitmap), straight;
    cv::remap(drawn, straight, map1, map2, cv::INTER_LINEAR);
    vpImage<unsigned char> J(1024, 1280);
    std::memcpy(J.bitmap, straight.data, 1280 * 1024);
    std::vector<Eigen::Vector2d> flat;
    for (const auto& P : renderer.corners()) flat.push_back(pinhole.project(cMo.act(P)));
    const auto found = detector.detect(J), found_drawn = detector.detect(I);
    ASSERT_EQ(found.size(), 1u) << "pose " << k;
    ASSERT_EQ(found_drawn.size(), 1u) << "pose " << k;
    sum2 += std::pow(cornerRms(found[0].corners, flat), 2);
    drawn_worst = std::max(drawn_worst, cornerRms(found_drawn[0].corners, flat));
  }
  EXPECT_LE(std::sqrt(sum2 / n), 0.15);  // the renderer's 0.12 px with a remap, and OpenCV's remap
  EXPECT_GT(drawn_worst, 5.0);
}

TEST(SceneLens, ARegionAndAPixelSetAreTheWholeImagesPixels) {
  // Through a lens camera's rays, a region and a pixel set of the image are its pixels, byte for byte.
  const SceneRenderer scene(lensSceneCamera(), 0, 0.1, tableScene());
  SceneFrame f;
  f.cMo = {sceneView()};
  f.noise_sigma = 1.0;
  f.time_s = 1.1;
  const vpImage<unsigned char> I = scene.render(f);
  vpImage<unsigned char> part;
  scene.render(f, 1, 301, 207, 777, 650, part);
  PixelMask mask;
  mask.reset(250, 150, 500, 500);
  mask.addGrid(3, 5, 4);
  vpImage<unsigned char> pixels;
  scene.renderPixels(f, mask, pixels);
  int differ = 0;
  for (int v = 207; v < 650; ++v)
    for (int u = 301; u < 777; ++u) differ += part[v][u] != I[v][u];
  for (int v = 150; v < 650; ++v)
    for (int u = 250; u < 750; ++u) differ += mask.on[static_cast<std::size_t>((v - 150) * 500 + (u - 250))] && pixels[v][u] != I[v][u];
  EXPECT_EQ(differ, 0);
}
