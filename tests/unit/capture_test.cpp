// SPDX-License-Identifier: GPL-2.0-or-later
// Frame sources (image folders, videos, raw MJPEG, devices that are absent), stereo pairing by
// time, and the footage tracker on rendered footage whose true poses are known.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <visp3/core/vpImageConvert.h>
#include <visp3/io/vpImageIo.h>

#include "camera/camera_io.h"
#include "capture/frame_source.h"
#include "geometry/error.h"
#include "servo/footage_tracker.h"
#include "vision/stream_finder.h"
#include "support/footage.h"
#include "vision/renderer.h"

using namespace asv;
namespace fs = std::filesystem;

namespace {

fs::path freshDir(const std::string& name) { return test::freshDir("asv_capture_" + name); }

vpImage<unsigned char> stripes(int k) {
  vpImage<unsigned char> I(48, 64);
  for (unsigned r = 0; r < I.getHeight(); ++r) {
    for (unsigned c = 0; c < I.getWidth(); ++c) I[r][c] = static_cast<unsigned char>(((c + 4 * k) / 8) % 2 ? 200 : 40);
  }
  return I;
}

std::vector<std::uint8_t> jpegOf(const vpImage<unsigned char>& I) {
  cv::Mat m;
  vpImageConvert::convert(I, m);
  std::vector<std::uint8_t> bytes;
  cv::imencode(".jpg", m, bytes);
  return bytes;
}

std::vector<CapturedFrame> readAll(FrameSource& s) {
  std::vector<CapturedFrame> out;
  while (std::optional<CapturedFrame> f = s.next()) out.push_back(std::move(*f));
  return out;
}

void expectRefused(const std::string& spec, const std::string& expect) {
  try {
    (void)openFrameSource(spec);
    ADD_FAILURE() << spec << " was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
  }
}

/// Frames at given times, for the pairing.
class TimedSource : public FrameSource {
 public:
  explicit TimedSource(std::vector<double> times) : FrameSource("timed"), times_(std::move(times)) {}
  FrameClock clock() const override { return FrameClock::Rate; }
  std::optional<CapturedFrame> next() override {
    if (k_ >= times_.size()) return std::nullopt;
    const int k = static_cast<int>(k_++);
    return deliver(k, times_[static_cast<std::size_t>(k)], vpImage<unsigned char>(2, 2, 0));
  }

 private:
  std::vector<double> times_;
  std::size_t k_ = 0;
};

}  // namespace

TEST(FrameSource, ImageFoldersCountMissingAndUnreadableFramesAndKeepTheRest) {
  const fs::path d = freshDir("images");
  for (int k : {0, 1, 3, 4}) vpImageIo::write(stripes(k), (d / ("f-" + std::to_string(k) + ".png")).string());
  std::ofstream(d / "f-5.png") << "not a png";
  vpImageIo::write(stripes(6), (d / "f-6.png").string());
  auto s = openFrameSource("images:" + (d / "f-%d.png").string() + "?fps=10");
  const std::vector<CapturedFrame> frames = readAll(*s);
  ASSERT_EQ(frames.size(), 5u);
  EXPECT_EQ(s->clock(), FrameClock::Rate);
  const int indices[] = {0, 1, 3, 4, 6};
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].index, indices[i]);
    EXPECT_NEAR(frames[i].t_s, indices[i] / 10.0, 1e-12);
    EXPECT_EQ(frames[i].image[10][5], stripes(indices[i])[10][5]);
  }
  ASSERT_EQ(s->skipped().size(), 2u);
  EXPECT_EQ(s->skipped()[0].index, 2);
  EXPECT_EQ(s->skipped()[1].index, 5);
  EXPECT_NE(s->skipped()[1].reason.find("f-5.png"), std::string::npos);
  // A glob takes the files in name order, numbered from 0.
  auto g = openFrameSource("images:" + (d / "f-*.png").string());
  EXPECT_EQ(readAll(*g).size(), 5u);
  EXPECT_EQ(g->skipped().size(), 1u);
}

TEST(FrameSource, VideoFilesGiveTheContainersTimesAndSurviveTruncation) {
  const fs::path d = freshDir("video");
  const std::string file = (d / "clip.avi").string();
  {
    cv::VideoWriter w(file, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 20.0, cv::Size(64, 48), false);
    ASSERT_TRUE(w.isOpened());
    for (int k = 0; k < 20; ++k) {
      cv::Mat m;
      vpImageConvert::convert(stripes(k), m);
      w.write(m);
    }
  }
  auto s = openFrameSource("video:" + file);
  const std::vector<CapturedFrame> frames = readAll(*s);
  ASSERT_EQ(frames.size(), 20u);
  EXPECT_EQ(s->clock(), FrameClock::Container);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(frames[k].index, static_cast<int>(k));
    EXPECT_NEAR(frames[k].t_s, k / 20.0, 1e-6);
    EXPECT_EQ(frames[k].image.getWidth(), 64u);
  }
  // Cut to 60 %: the frames before the cut are kept, each of the 20 the header declares is either
  // read or listed as skipped, and nothing throws.
  const auto size = fs::file_size(file);
  fs::resize_file(file, size * 6 / 10);
  auto cut = openFrameSource("video:" + file);
  const std::vector<CapturedFrame> kept = readAll(*cut);
  EXPECT_GE(kept.size(), 1u);
  EXPECT_LT(kept.size(), 20u);
  for (std::size_t k = 0; k < kept.size(); ++k) {
    EXPECT_EQ(kept[k].index, static_cast<int>(k));
    EXPECT_NEAR(kept[k].t_s, k / 20.0, 1e-6);
  }
  EXPECT_EQ(kept.size() + cut->skipped().size(), 20u);
  if (!cut->skipped().empty()) {
    EXPECT_EQ(cut->skipped().front().index, static_cast<int>(kept.size()));
  }
}

TEST(FrameSource, RawMjpegSkipsACorruptAndACutFrame) {
  const fs::path d = freshDir("mjpeg");
  std::vector<std::uint8_t> bytes;
  for (int k = 0; k < 6; ++k) {
    std::vector<std::uint8_t> j = jpegOf(stripes(k));
    if (k == 2) std::fill(j.begin() + 4, j.end() - 2, 0x11);  // start and end markers kept, the rest garbage
    if (k == 5) j.resize(j.size() / 2);                        // the stream cut mid-frame
    bytes.insert(bytes.end(), j.begin(), j.end());
  }
  const std::string file = (d / "stream.mjpeg").string();
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  auto s = openFrameSource("video:" + file + "?fps=15");
  const std::vector<CapturedFrame> frames = readAll(*s);
  ASSERT_EQ(frames.size(), 4u);
  const int indices[] = {0, 1, 3, 4};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(frames[i].index, indices[i]);
    EXPECT_NEAR(frames[i].t_s, indices[i] / 15.0, 1e-12);
  }
  ASSERT_EQ(s->skipped().size(), 2u);
  EXPECT_EQ(s->skipped()[0].index, 2);
  EXPECT_EQ(s->skipped()[1].index, 5);
}

TEST(FrameSource, BadSpecsAndAbsentDevicesAreRefusedByName) {
  expectRefused("camera0", "expected KIND:WHAT");
  expectRefused("webcam:0", "unknown kind 'webcam'");
  expectRefused("images:/nonexistent_asv/f-%d.png", "/nonexistent_asv");
  expectRefused("images:/tmp/f-%d.png?fps=-3", "fps=-3");
  expectRefused("images:/tmp/f-%d.png?speed=2", "unknown option 'speed'");
  expectRefused("video:/nonexistent_asv.mp4", "no such file '/nonexistent_asv.mp4'");
  expectRefused("v4l2:/dev/video_asv_absent", "no device '/dev/video_asv_absent'");
  expectRefused("v4l2:/dev/null?fps=30", "25 or 50");
  expectRefused("dc1394:xyz", "GUID 'xyz'");
  expectRefused("dc1394:0", "dc1394:0");
  const fs::path d = freshDir("notvideo");
  std::ofstream(d / "x.avi") << "plain text, not a video";
  expectRefused("video:" + (d / "x.avi").string(), "OpenCV opens no video stream");
}

TEST(StereoFrameSource, PairsByNearestTimeWithinTheSkewAndCountsTheRest) {
  StereoFrameSource s(std::make_unique<TimedSource>(std::vector<double>{0.0, 0.033, 0.066, 0.1}),
                      std::make_unique<TimedSource>(std::vector<double>{0.001, 0.05, 0.068, 0.2}), 0.01);
  std::vector<std::pair<double, double>> pairs;
  while (auto p = s.next()) pairs.emplace_back(p->first.t_s, p->second.t_s);
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0], std::make_pair(0.0, 0.001));
  EXPECT_EQ(pairs[1], std::make_pair(0.066, 0.068));
  EXPECT_EQ(s.unpaired(1), 2);
  EXPECT_EQ(s.unpaired(2), 1);
  // Of two candidates within the skew, the nearer is taken.
  StereoFrameSource n(std::make_unique<TimedSource>(std::vector<double>{0.0, 0.010}), std::make_unique<TimedSource>(std::vector<double>{0.008}), 0.01);
  const auto p = n.next();
  ASSERT_TRUE(p);
  EXPECT_DOUBLE_EQ(p->first.t_s, 0.010);
  EXPECT_EQ(n.unpaired(1), 1);
  EXPECT_THROW(StereoFrameSource(std::make_unique<TimedSource>(std::vector<double>{}), std::make_unique<TimedSource>(std::vector<double>{}), -1.0),
               InputError);
}

using test::footageCamera;
using test::trueCMo;

TEST(FootageTracker, RenderedFootageOfAMovingTagIsTrackedAndPredictedBetterThanHoldingThePose) {
  const fs::path d = freshDir("footage");
  const TargetSpec tag = parseTargetSpec("apriltag:36h11:0.1");
  const CameraModel cam = footageCamera();
  constexpr int kFrames = 60;
  test::writeTagFootage(d, "f", tag, kFrames, 30.0);
  auto source = openFrameSource("images:" + (d / "f-%d.png").string() + "?fps=30");
  FootageTracker tracker(tag, cam);
  double worst_mm = 0.0;
  int detected = 0;
  while (auto f = source->next()) {
    const TrackedFrame t = tracker.track(*f);
    if (!t.detected) continue;
    ++detected;
    worst_mm = std::max(worst_mm, 1e3 * (t.cMo->t - trueCMo(t.t_s).t).norm());
    if (t.index > 0) {
      EXPECT_TRUE(t.cMo_predicted.has_value());
    }
  }
  const TrackSummary s = tracker.summary(static_cast<int>(source->skipped().size()));
  std::printf("footage: %d/%d detected, worst position error %.2f mm; prediction median %.3f px (RMS %.3f), held pose %.3f px, ratio %.3f; "
              "3 ahead %.3f px\n",
              detected, kFrames, worst_mm, s.prediction_median_px, s.prediction_rms_px, s.constant_position_median_px, s.ratio, s.ahead_median_px);
  EXPECT_EQ(detected, kFrames);
  EXPECT_EQ(s.frames, kFrames);
  EXPECT_EQ(s.skipped, 0);
  EXPECT_EQ(s.scored, kFrames - 1);
  // Every frame after the first searched first about where the tag was, and found there.
  EXPECT_EQ(s.region_searches, kFrames - 1);
  EXPECT_EQ(s.found_in_region, kFrames - 1);
  EXPECT_LT(worst_mm, 3.0);
  EXPECT_LT(s.ratio, 0.6);
  EXPECT_GT(s.ahead_median_px, s.prediction_median_px);
  // A frame of another size than the camera's is refused by name.
  EXPECT_THROW(tracker.track(CapturedFrame{99, 10.0, vpImage<unsigned char>(10, 10, 0)}), InputError);
}

TEST(StreamFinder, SearchesWhereTheTargetWasAndTheWholeImageWhenItJumps) {
  const TargetSpec tag = parseTargetSpec("apriltag:36h11:0.1:0");
  const TagRenderer renderer(tag, 0);
  const CameraModel cam = footageCamera();
  const auto at = [](double x) { return Pose(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitX(), M_PI), Eigen::Vector3d(x, 0.0, 0.6)); };
  StreamFinder finder(tag);
  StreamFinder whole(tag, false);
  // Three frames sliding right 1 cm a frame, then a jump of 30 cm (about 300 px) to the left.
  const double xs[] = {0.10, 0.11, 0.12, -0.18};
  for (int k = 0; k < 4; ++k) {
    const vpImage<unsigned char> image = renderer.render(cam, at(xs[k]));
    const std::optional<TargetPoints> p = finder.next(image), q = whole.next(image);
    ASSERT_TRUE(p && q) << "frame " << k;
    EXPECT_FALSE(whole.region().has_value());
    // The same corners as the whole image's search, to libapriltag's refinement in a smaller image
    // (measured up to 0.044 px on these noise-free frames).
    for (std::size_t i = 0; i < p->pixels.size(); ++i) EXPECT_LT((p->pixels[i] - q->pixels[i]).norm(), 0.1) << "frame " << k;
    if (k == 0) {
      EXPECT_FALSE(finder.region().has_value());  // nothing seen yet: the whole image
    } else if (k < 3) {
      ASSERT_TRUE(finder.region().has_value());
      EXPECT_TRUE(finder.foundInRegion()) << "frame " << k;
      const PixelRegion& r = *finder.region();
      EXPECT_LT(static_cast<double>(r.x1 - r.x0) * (r.y1 - r.y0), 0.25 * 640 * 480);  // a fraction of the image
      for (const Eigen::Vector2d& px : p->pixels) EXPECT_TRUE(px.x() > r.x0 && px.x() < r.x1 && px.y() > r.y0 && px.y() < r.y1);
    } else {
      ASSERT_TRUE(finder.region().has_value());
      EXPECT_FALSE(finder.foundInRegion());  // it jumped: found by the whole image's search
    }
  }
  EXPECT_THROW(StreamFinder(tag, true, -1.0), InputError);
  EXPECT_THROW(StreamFinder(parseTargetSpec("chessboard:9x6:0.03")).nextTags(vpImage<unsigned char>(480, 640, 0)), InputError);
}

TEST(FootageTracker, FindsTheBoardInEveryRealImageWhereOpenCvFindsItOnItsOwn) {
  // Bouguet's left images (Debian's opencv-doc) and his left camera as OpenCV's sample wrote it.
  const std::string dir = ASV_OPENCV_SAMPLES_DIR;
  auto source = openFrameSource("images:" + dir + "/left%02d.jpg");
  FootageTracker tracker(parseTargetSpec("chessboard:9x6:0.03"), readCamera(dir + "/left_intrinsics.yml"));
  int opencv = 0, both = 0;
  while (auto f = source->next()) {
    cv::Mat m;
    vpImageConvert::convert(f->image, m);
    std::vector<cv::Point2f> corners;
    const bool by_opencv = cv::findChessboardCorners(m, cv::Size(9, 6), corners);
    const TrackedFrame t = tracker.track(*f);
    opencv += by_opencv ? 1 : 0;
    both += by_opencv && t.detected ? 1 : 0;
    if (t.detected) {
      // (OpenCV's sample calibration of this camera reprojects the boards at 0.2 - 1.2 px.)
      EXPECT_LT(t.reprojection_rms_px, 2.0) << "frame " << t.index;
    }
  }
  // left01 .. left14 without left10: 13 frames, index 10 listed as missing.
  EXPECT_EQ(source->framesRead(), 13);
  ASSERT_EQ(source->skipped().size(), 1u);
  EXPECT_EQ(source->skipped()[0].index, 10);
  EXPECT_GE(opencv, 12);
  EXPECT_GE(both, static_cast<int>(std::ceil(0.99 * opencv)));
}

TEST(FootageTracker, TwoCamerasPairedByTimeGiveTheStereoPose) {
  // The moving tag of the footage test seen by a rig (12 cm baseline, camera 2 turned 3 deg in):
  // two image folders, paired by time within 10 ms.
  const fs::path d = freshDir("stereo_footage");
  const TargetSpec tag = parseTargetSpec("apriltag:36h11:0.1");
  const CameraModel cam = footageCamera();
  const Pose c2Mc1(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitY(), -3.0 * M_PI / 180), Eigen::Vector3d(-0.12, 0.0, 0.0));
  const StereoRig rig(cam, cam, c2Mc1);
  constexpr int kFrames = 30;
  test::writeTagFootage(d, "a", tag, kFrames, 30.0);
  test::writeTagFootage(d, "b", tag, kFrames, 30.0, c2Mc1, 1001);
  StereoFrameSource pairs(openFrameSource("images:" + (d / "a-%d.png").string() + "?fps=30"),
                          openFrameSource("images:" + (d / "b-%d.png").string() + "?fps=30"), 0.010);
  FootageTracker stereo(tag, rig);
  const std::vector<TrackedFrame> frames = trackAll(stereo, pairs);
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(kFrames));
  EXPECT_EQ(pairs.unpaired(1) + pairs.unpaired(2), 0);
  auto mono_source = openFrameSource("images:" + (d / "a-%d.png").string() + "?fps=30");
  FootageTracker mono(tag, cam);
  const std::vector<TrackedFrame> alone = trackAll(mono, *mono_source);
  double stereo_err = 0, mono_err = 0;
  for (int k = 0; k < kFrames; ++k) {
    const TrackedFrame& f = frames[static_cast<std::size_t>(k)];
    ASSERT_TRUE(f.detected && f.stereo) << "frame " << k;
    stereo_err += (f.cMo->t - trueCMo(f.t_s).t).norm() / kFrames;
    mono_err += (alone[static_cast<std::size_t>(k)].cMo->t - trueCMo(f.t_s).t).norm() / kFrames;
  }
  std::printf("stereo footage: mean position error %.3f mm with both cameras, %.3f mm with camera 1 alone; ratio %.3f\n", 1e3 * stereo_err,
              1e3 * mono_err, stereo.summary(0).ratio);
  EXPECT_LT(stereo_err, 0.002);
  EXPECT_LT(stereo_err, mono_err);  // the baseline fixes the depth a 10 cm tag alone leaves loose
  EXPECT_LT(stereo.summary(0).ratio, 0.6);
  // A pair needs a tracker made with a rig.
  const CapturedFrame blank{0, 0.0, vpImage<unsigned char>(480, 640, 0)};
  EXPECT_THROW(mono.track(blank, blank), InputError);
}
