// SPDX-License-Identifier: GPL-2.0-or-later
// The servo loop's nodes on recorded footage, over memq:// in one process: the footage cameras node
// replays a rendered sequence at its own rate, the footage estimator turns its features into poses,
// the scenario's robot and controller run beside them; the poses are asv track's, bit for bit.
#include <gtest/gtest.h>

#include <filesystem>

#include "camera/camera_io.h"
#include "geometry/error.h"
#include "messaging/footage_nodes.h"
#include "sim/rig_calibration.h"
#include "stereo/rig_io.h"
#include "support/footage.h"
#include "support/test_util.h"

using namespace asv;
using namespace asv::msg;
namespace fs = std::filesystem;

namespace {

fs::path freshDir(const std::string& name) { return test::freshDir("asv_footage_nodes_" + name); }

/// The poses the target_pose channel carried, by seq.
struct PoseLog {
  explicit PoseLog(lcm::LCM& lcm, const std::string& channel) { lcm.subscribe(channel, &PoseLog::on, this); }
  void on(const lcm::ReceiveBuffer* rb, const std::string&) {
    asv::pose_t m;
    std::string why;
    ASSERT_TRUE(safeDecode(rb->data, rb->data_size, m, why)) << why;
    const PoseMessage p = fromMessage(m);
    poses[p.seq] = p.estimate.c1Mo;
  }
  std::map<std::int64_t, std::optional<Pose>> poses;
};

/// Replays `sources` through the four nodes (the estimator made by `request`) and compares every
/// frame's pose with asv track's run on the same frames.
void expectPosesOfAsvTrack(const FootageSources& sources, const FootageNodeRequest& request, const FootageRequest& track, int frames) {
  const FootageRun run = runFootage(track);
  ASSERT_EQ(run.frames.size(), static_cast<std::size_t>(frames));
  const Scenario sc = loadCalibratedScenario(test::sourcePath("config/scenario/default.yaml"));
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  const Channels ch;
  RobotNode robot(lcm, ch, sc, 500.0);
  FootageCamerasNode cameras(lcm, ch, sources);
  FootageNodeRequest r = request;
  r.sources = sources;
  r.sources.source.clear();  // the estimator's share of the request
  std::unique_ptr<Node> estimator = makeFootageNode("estimator", lcm, ch, r);
  ControllerNode controller(lcm, ch, sc);
  PoseLog log(lcm, ch.target_pose);
  std::atomic<bool> stop{false};
  const std::int64_t t0 = wallMicros();
  ASSERT_TRUE(spin(lcm, {&robot, &cameras, estimator.get(), &controller}, stop, t0 + 60'000'000));
  ASSERT_TRUE(cameras.finished()) << "the footage did not end within 60 s";
  // The replay ran at the footage's own rate (30 fps).
  EXPECT_GE(static_cast<double>(wallMicros() - t0) * 1e-6, (frames - 1) / 30.0);
  const auto& est = dynamic_cast<const FootageEstimatorNode&>(*estimator);
  ASSERT_EQ(est.frames().size(), run.frames.size());
  ASSERT_EQ(log.poses.size(), run.frames.size());
  int detected = 0;
  for (const TrackedFrame& t : run.frames) {
    const TrackedFrame& n = est.frames()[static_cast<std::size_t>(&t - run.frames.data())];
    ASSERT_EQ(n.index, t.index);
    ASSERT_EQ(n.detected, t.detected) << "frame " << t.index;
    ASSERT_EQ(n.stereo, t.stereo) << "frame " << t.index;
    ASSERT_EQ(log.poses.at(t.index).has_value(), t.detected) << "frame " << t.index;
    if (!t.detected) continue;
    ++detected;
    // Bit for bit: the same corners (doubles over LCM), the same code from corners to pose. On the
    // wire, as pose_t: to the receiver's normalisation of the quaternion (an ulp).
    EXPECT_EQ(n.cMo->matrix(), t.cMo->matrix()) << "frame " << t.index;
    EXPECT_LT((log.poses.at(t.index)->matrix() - t.cMo->matrix()).cwiseAbs().maxCoeff(), 1e-15) << "frame " << t.index;
    // The filter's times are the stamps (whole microseconds) less the first: equal to rounding.
    EXPECT_LT((n.cMo_filtered->t - t.cMo_filtered->t).norm(), 1e-6) << "frame " << t.index;
  }
  EXPECT_EQ(detected, frames);
  EXPECT_EQ(est.counters().invalid + est.counters().decode_errors + est.counters().stale, 0) << est.counters().last_error;
  EXPECT_GT(controller.counters().received, frames);  // the controller acted on them
}

}  // namespace

TEST(FootageNodes, ARecordedSequenceThroughTheFourNodesGivesAsvTracksPoses) {
  const fs::path d = freshDir("mono");
  constexpr int kFrames = 30;
  const TargetSpec tag = parseTargetSpec("apriltag:36h11:0.1");
  test::writeTagFootage(d, "f", tag, kFrames, 30.0);
  const std::string camera = (d / "camera.yaml").string();
  writeCameraYaml(camera, test::footageCamera());
  const std::string source = "images:" + (d / "f-%d.png").string() + "?fps=30";
  FootageSources s{source, "", "apriltag:36h11:0.1", 0.010, true};
  FootageNodeRequest r;
  r.camera = camera;
  expectPosesOfAsvTrack(s, r, FootageRequest{source, camera, "", "", s.target, {}, 0.010, {}}, kFrames);
}

TEST(FootageNodes, TwoRecordedCamerasThroughTheNodesGiveAsvTracksStereoPoses) {
  const fs::path d = freshDir("stereo");
  constexpr int kFrames = 20;
  const TargetSpec tag = parseTargetSpec("apriltag:36h11:0.1");
  const Pose c2Mc1(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitY(), -3.0 * M_PI / 180), Eigen::Vector3d(-0.12, 0.0, 0.0));
  test::writeTagFootage(d, "a", tag, kFrames, 30.0);
  test::writeTagFootage(d, "b", tag, kFrames, 30.0, c2Mc1, 1001);
  const std::string rig = (d / "rig.yaml").string();
  saveRig(rig, RigFile{StereoRig(test::footageCamera(), test::footageCamera(), c2Mc1), std::nullopt, std::nullopt});
  const std::string a = "images:" + (d / "a-%d.png").string() + "?fps=30", b = "images:" + (d / "b-%d.png").string() + "?fps=30";
  FootageSources s{a, b, "apriltag:36h11:0.1", 0.010, true};
  FootageNodeRequest r;
  r.rig = rig;
  expectPosesOfAsvTrack(s, r, FootageRequest{a, "", b, rig, s.target, {}, 0.010, {}}, kFrames);
}

TEST(FootageNodes, ChessboardsOtherNodesAndMissingFilesAreRefusedByName) {
  lcm::LCM lcm("memq://");
  const Channels ch;
  const auto refused = [&](const std::string& kind, const FootageNodeRequest& r, const std::string& expect) {
    try {
      makeFootageNode(kind, lcm, ch, r);
      ADD_FAILURE() << kind << ": accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  };
  FootageNodeRequest r;
  r.sources.source = "images:/nonexistent/f-%d.png";
  refused("cameras", r, "--target");
  r.sources.target = "chessboard:9x6:0.03";
  refused("cameras", r, "chessboard");
  r.sources.target = "apriltag:36h11:0.1";
  refused("cameras", r, "/nonexistent");
  refused("robot", r, "only the cameras and estimator");
  refused("estimator", r, "--source is the cameras node's");
  r.sources.source.clear();
  refused("estimator", r, "--camera");
  r.camera = "/nonexistent/camera.yaml";
  refused("estimator", r, "/nonexistent/camera.yaml");
}
