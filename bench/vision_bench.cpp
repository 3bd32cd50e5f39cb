// SPDX-License-Identifier: GPL-2.0-or-later
// Rendering and AprilTag detection, one thread (OpenCV, OpenMP, Eigen set to one thread first; the
// setting is printed):
//  1. speed at 640x480, median of R frames: the reference vpImageSimulator and asv's direct renderer,
//     without and with 2x2 anti-aliasing, and detection on clean and noisy (sigma = 2 gray levels)
//     frames, with each detection's corner RMS against the true projection;
//  2. corner accuracy: the tag rendered by each renderer (default options: 2x2 supersampled) at P
//     seeded poses about 0.35 m away in both 1280x1024 paper cameras, detected by the project's
//     detector (decimate 1), the detected corners against the true projections of the tag's corners:
//     mean bias in u and v, RMS and max of the corner error; and the two renders against each other;
//  3. motion blur: the direct render (2x2 supersampled) of one pose against the motion-blurred render
//     of a 3 px image motion during the exposure, in the servo's default camera
//     (config/cameras/paper_c1.yaml) at 0.35 m, median of R frames each, the two interleaved.
// Usage: asv_bench_vision [--frames R] [--poses P]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "camera/camera_io.h"
#include "one_thread.h"
#include "paper/reference_setup.h"
#include "vision/detector.h"
#include "vision/renderer.h"
#include "numerics/timing.h"

using namespace asv;

namespace {
/// Median wall time of n calls f(i), in ms (lib/numerics/timing.h).
template <typename F>
double medianMs(int n, F&& f) {
  return 1e3 * medianSeconds(n, std::forward<F>(f));
}

/// The detected corners against the true projections of the same corners (the detector's own
/// correspondence, TagDetection::object): RMS of the error's length (px); NAN if not exactly one tag.
double cornerRms(const std::vector<TagDetection>& found, const CameraModel& cam, const Pose& cMo) {
  if (found.size() != 1) return NAN;
  double sq = 0;
  for (std::size_t k = 0; k < found[0].corners.size(); ++k) sq += (found[0].corners[k] - cam.project(cMo.act(found[0].object[k]))).squaredNorm();
  return std::sqrt(sq / static_cast<double>(found[0].corners.size()));
}

/// A tag facing the camera (R_x(pi) times a tilt of up to 0.3 rad about x and y, up to 1 rad about
/// z), up to 3 cm off the optical axis, `depth` +- 5 cm away.
Pose randomTagPose(std::mt19937_64& rng, double depth) {
  std::uniform_real_distribution<double> u(-1, 1);
  const Quaternion facing = Quaternion::fromAxisAngle(Eigen::Vector3d::UnitX(), M_PI);
  return {(facing * Quaternion::fromEulerXYZ({0.3 * u(rng), 0.3 * u(rng), u(rng)})).normalized(),
          Eigen::Vector3d(0.03 * u(rng), 0.03 * u(rng), depth + 0.05 * u(rng))};
}

struct CornerStats {
  int tags = 0, detected = 0;
  double sum_u = 0, sum_v = 0, sum_sq = 0, max = 0;
  int corners = 0;
  void add(const std::vector<TagDetection>& found, const CameraModel& cam, const Pose& cMo) {
    ++tags;
    if (found.size() != 1) return;
    ++detected;
    for (std::size_t k = 0; k < found[0].corners.size(); ++k) {
      const Eigen::Vector2d e = found[0].corners[k] - cam.project(cMo.act(found[0].object[k]));
      sum_u += e.x();
      sum_v += e.y();
      sum_sq += e.squaredNorm();
      max = std::max(max, e.norm());
      ++corners;
    }
  }
};
}  // namespace

int main(int argc, char** argv) {
  const std::string threads = bench::useOneThread();
  int frames = 30, poses = 20;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) frames = std::max(1, std::atoi(argv[++i]));
    else if (a == "--poses" && i + 1 < argc) poses = std::max(1, std::atoi(argv[++i]));
    else {
      std::cerr << "usage: asv_bench_vision [--frames R] [--poses P]\n";
      return a == "--help" ? 0 : 2;
    }
  }
  const TargetSpec spec = parseTargetSpec("apriltag:36h11:0.1");
  const TagRenderer renderer(spec, 3);
  const CameraModel cam(600, 1.0, 319.5, 239.5, 0.0, 640, 480);
  // The printed face towards the camera (its z against the optical axis), tilted.
  const Pose cMo(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitX(), M_PI) * Quaternion::fromEulerXYZ({0.2, -0.1, 0.3}),
                 Eigen::Vector3d(0.01, -0.02, 0.5));
  RenderOptions plain, aa, noisy, ref_plain, ref_aa;
  plain.supersample = 1;
  noisy.noise_sigma = 2.0;
  ref_plain = plain;
  ref_plain.reference_simulator = true;
  ref_aa = aa;
  ref_aa.reference_simulator = true;
  // The reference: ViSP's vpImageSimulator (the pinhole view, then the distortion remap).
  const double t_plain = medianMs(frames, [&](int) { renderer.render(cam, cMo, ref_plain); });
  const double t_ref_aa = medianMs(frames, [&](int) { renderer.render(cam, cMo, ref_aa); });
  const double t_direct = medianMs(frames, [&](int) { renderer.render(cam, cMo, plain); });
  const double t_aa = medianMs(frames, [&](int) { renderer.render(cam, cMo, aa); });
  const vpImage<unsigned char> clean = renderer.render(cam, cMo, aa), noise = renderer.render(cam, cMo, noisy);
  AprilTagDetector detector(spec, true), detector2(spec, true, 2.0), detector2q(spec, true, 2.0, 0.8);
  const double t_det = medianMs(frames, [&](int) { detector.detect(clean); });
  const double t_det_noise = medianMs(frames, [&](int) { detector.detect(noise); });
  const double t_det2 = medianMs(frames, [&](int) { detector2.detect(clean); });
  const double t_det2_noise = medianMs(frames, [&](int) { detector2.detect(noise); });
  const double t_det2q = medianMs(frames, [&](int) { detector2q.detect(clean); });
  const double t_det2q_noise = medianMs(frames, [&](int) { detector2q.detect(noise); });
  const auto rms = [&](AprilTagDetector& d, const vpImage<unsigned char>& I) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(3) << cornerRms(d.detect(I), cam, cMo);
    return s.str();
  };
  std::cout << "Run with " << threads << ".\n\n"
            << std::fixed << std::setprecision(2)
            << "| step (640x480, one thread) | ms per frame | vs vpImageSimulator, no AA | corner RMS vs the true projection (px) |\n|---|---|---|---|\n"
            << "| render, vpImageSimulator (reference), no anti-aliasing | " << t_plain << " | 1.00 | - |\n"
            << "| render, vpImageSimulator (reference), 2x2 supersampled | " << t_ref_aa << " | " << t_ref_aa / t_plain << " | - |\n"
            << "| render, asv direct, no anti-aliasing | " << t_direct << " | " << t_direct / t_plain << " | - |\n"
            << "| render, asv direct, 2x2 supersampled | " << t_aa << " | " << t_aa / t_plain << " | - |\n"
            << "| detect (decimate 1), clean | " << t_det << " | " << t_det / t_plain << " | " << rms(detector, clean) << " |\n"
            << "| detect (decimate 1), noise sigma 2 | " << t_det_noise << " | " << t_det_noise / t_plain << " | " << rms(detector, noise) << " |\n"
            << "| detect (decimate 2), clean | " << t_det2 << " | " << t_det2 / t_plain << " | " << rms(detector2, clean) << " |\n"
            << "| detect (decimate 2), noise sigma 2 | " << t_det2_noise << " | " << t_det2_noise / t_plain << " | " << rms(detector2, noise) << " |\n"
            << "| detect (decimate 2, quad_sigma 0.8), clean | " << t_det2q << " | " << t_det2q / t_plain << " | " << rms(detector2q, clean) << " |\n"
            << "| detect (decimate 2, quad_sigma 0.8), noise sigma 2 | " << t_det2q_noise << " | " << t_det2q_noise / t_plain << " | "
            << rms(detector2q, noise) << " |\n";

  // 2. Corner accuracy in the paper's cameras, both renderers on the same poses.
  const paper::ReferenceSetup setup = paper::loadReferenceSetup(std::string(ASV_SOURCE_DIR) + "/config/paper/reference.yaml");
  constexpr double kDepth = 0.35;
  constexpr std::uint64_t kSeed = 35;
  std::mt19937_64 rng(kSeed);
  RenderOptions direct, reference;  // the defaults: 2x2 supersampled, no noise
  reference.reference_simulator = true;
  CornerStats s_direct, s_reference;
  double gray_sum = 0, gray_max = 0, apart_max = 0;
  int frames_compared = 0;
  for (const CameraModel& c : {setup.camera1, setup.camera2}) {
    for (int k = 0; k < poses; ++k) {
      const Pose pose = randomTagPose(rng, kDepth);
      const vpImage<unsigned char> a = renderer.render(c, pose, direct), b = renderer.render(c, pose, reference);
      const std::vector<TagDetection> da = detector.detect(a), db = detector.detect(b);
      s_direct.add(da, c, pose);
      s_reference.add(db, c, pose);
      double diff = 0;
      for (unsigned i = 0; i < a.getSize(); ++i) diff += std::abs(int(a.bitmap[i]) - int(b.bitmap[i]));
      diff /= a.getSize();
      gray_sum += diff;
      gray_max = std::max(gray_max, diff);
      ++frames_compared;
      if (da.size() == 1 && db.size() == 1) {
        for (std::size_t j = 0; j < da[0].corners.size(); ++j) apart_max = std::max(apart_max, (da[0].corners[j] - db[0].corners[j]).norm());
      }
    }
  }
  std::cout << "\nCorner accuracy: tag36h11 0.10 m at " << kDepth << " m (+-0.05 m, seed " << kSeed << "), " << poses
            << " poses in each 1280x1024 paper camera (config/paper/reference.yaml), rendered 2x2 supersampled by each renderer, "
               "detected at decimate 1; error = detected corner - true projection:\n\n"
            << "| renderer | tags detected | mean bias u (px) | mean bias v (px) | RMS (px) | max (px) |\n|---|---|---|---|---|---|\n";
  for (const auto& [name, st] : {std::pair<const char*, const CornerStats&>{"asv direct", s_direct}, {"vpImageSimulator (reference)", s_reference}}) {
    const double n = std::max(1, st.corners);
    std::cout << "| " << name << " | " << st.detected << " of " << st.tags << " | " << std::showpos << std::setprecision(3) << st.sum_u / n
              << " | " << st.sum_v / n << std::noshowpos << " | " << std::sqrt(st.sum_sq / n) << " | " << st.max << " |\n";
  }
  std::cout << "\nasv direct against vpImageSimulator on the same " << frames_compared << " frames: mean |gray difference| per pixel "
            << std::setprecision(3) << gray_sum / frames_compared << " (largest frame " << gray_max << "), detected corners at most "
            << apart_max << " px apart.\n";

  // 3. Motion blur: one pose against the time average over a 3 px sideways motion (the tag centre's
  // image moves 3 px along u), the same tilted tag in the servo's camera at 0.35 m.
  const CameraModel servo_cam = readCamera(std::string(ASV_SOURCE_DIR) + "/config/cameras/paper_c1.yaml");
  const Pose open(cMo.q, Eigen::Vector3d(0.0, 0.0, kDepth));
  const Pose close = Pose(Quaternion(), Eigen::Vector3d(3.0 * kDepth / servo_cam.fx(), 0.0, 0.0)) * open;
  const std::size_t samples = renderer.motionSamples(servo_cam, open, close, direct).size();
  // Interleaved frame by frame, so that both see the same share of a busy machine (the ratio is the
  // figure reported); the median of each.
  double t_single = 0, t_blurred = 0;
  {
    std::vector<double> single, blurred;
    single.reserve(static_cast<std::size_t>(frames));
    blurred.reserve(static_cast<std::size_t>(frames));
    for (int i = 0; i < frames; ++i) {
      single.push_back(medianMs(1, [&](int) { renderer.render(servo_cam, open, direct); }));
      blurred.push_back(medianMs(1, [&](int) { renderer.render(servo_cam, open, close, direct); }));
    }
    const auto median = [](std::vector<double>& t) {
      std::nth_element(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(t.size() / 2), t.end());
      return t[t.size() / 2];
    };
    t_single = median(single);
    t_blurred = median(blurred);
  }
  std::cout << std::setprecision(2) << "\nMotion blur: tag36h11 0.10 m at " << kDepth << " m in config/cameras/paper_c1.yaml (" << servo_cam.width() << "x"
            << servo_cam.height() << "), asv direct, 2x2 supersampled, median of " << frames << " frames each (interleaved); the blurred frame averages "
            << samples << " time samples over a 3 px motion (motion_step_px " << direct.motion_step_px << ", the tilted tag's farthest-moving corner a little over 3 px):\n\n"
            << "| render (one thread) | us per frame | vs single pose |\n|---|---|---|\n"
            << std::setprecision(0) << "| single pose | " << 1e3 * t_single << " | 1.00 |\n"
            << "| motion-blurred, 3 px | " << 1e3 * t_blurred << " | " << std::setprecision(2) << t_blurred / t_single << " |\n";
  return 0;
}
