// SPDX-License-Identifier: GPL-2.0-or-later
// The real ViSP recordings, images -> target poses -> hand-eye, against ViSP's published results.
#include <gtest/gtest.h>

#include <visp3/io/vpImageIo.h>

#include "calibration/dataset_io.h"
#include "calibration/peers.h"
#include "camera/camera_io.h"
#include "geometry/error.h"
#include "support/test_util.h"
#include "vision/target_pose.h"

using namespace asv;

namespace {
struct Recording {
  std::vector<Pose> rMe, cMo;
};

Recording load(const std::string& dir, const std::string& camera, const std::string& target, bool visp_compatible) {
  const vpCameraParameters cam = readVispCameraXml(test::datasetPath(dir + "/" + camera)).parameters;
  const TargetSpec spec = parseTargetSpec(target);
  Recording r;
  for (int i = 1; i <= 8; ++i) {
    vpImage<unsigned char> I;
    vpImageIo::read(I, test::datasetPath(dir + "/franka_image-" + std::to_string(i) + ".png"));
    const auto pose = targetPoseFromImage(I, spec, cam, visp_compatible);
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
