// SPDX-License-Identifier: GPL-2.0-or-later
// `asv track`'s filter and speed on rendered footage whose truth is known, side by side in one run:
// a 0.1 m tag36h11 moving in front of a 640x480 camera at 30 fps, 1 gray level of noise, along
// smooth random paths (sums of sinusoids, seeded) and along paths that turn sharply. Predictors of
// each frame's target points, scored against the points detected in it (median of the mean px
// error): holding the last measured pose, extrapolating the last two (constant velocity, naive),
// and asv's filters (cv, ca, imm) one and three frames ahead. Speed: FootageTracker::track per frame
// (detection in the region about the prediction, pose, filter) on one thread, beside the same
// tracker searching whole images and ViSP's vpDetectorAprilTag::detect alone.
// Usage: asv_bench_track [--frames N] [--seeds S] [--accel SIGMA] [--angular SIGMA] [--jerk SIGMA] [--angular-jerk SIGMA] [--quiet SIGMA]
// (the filters' process noise)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <random>
#include <visp3/detection/vpDetectorAprilTag.h>

#include "one_thread.h"
#include "servo/footage_tracker.h"
#include "vision/renderer.h"

using namespace asv;

namespace {

using Clock = std::chrono::steady_clock;

/// A smooth random path (three sinusoids per axis, 0.2 - 1.2 Hz) or, `sharp`, one that reverses
/// its direction every 0.4 s.
struct Path {
  Eigen::Matrix<double, 6, 3> amp, freq, phase;
  bool sharp = false;
  Pose at(double t) const {
    Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Zero();
    for (int i = 0; i < 6; ++i) {
      for (int k = 0; k < 3; ++k) x[i] += amp(i, k) * std::sin(2 * M_PI * freq(i, k) * t + phase(i, k));
    }
    if (sharp) {
      const double saw = std::fmod(t, 0.8) / 0.4;  // 0..2: up then down, a corner every 0.4 s
      x[0] += 0.05 * (saw < 1 ? saw : 2 - saw);
    }
    const Quaternion q = Quaternion::fromAxisAngle(Eigen::Vector3d::UnitX(), M_PI) * Quaternion::fromEulerXYZ({x[3], x[4], x[5]});
    return Pose(q, Eigen::Vector3d(x[0], x[1], 0.55 + x[2]));
  }
};

Path randomPath(std::uint64_t seed, bool sharp) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Path p;
  p.sharp = sharp;
  for (int i = 0; i < 6; ++i) {
    for (int k = 0; k < 3; ++k) {
      p.amp(i, k) = (i < 3 ? 0.03 : 0.12) * u(rng) / (k + 1);
      p.freq(i, k) = 0.2 + u(rng);
      p.phase(i, k) = 2 * M_PI * u(rng);
    }
  }
  return p;
}

double meanError(const CameraModel& cam, const Pose& cMo, const TargetPoints& pts) {
  double sum = 0;
  for (std::size_t i = 0; i < pts.object.size(); ++i) {
    Eigen::Vector2d uv;
    if (!cam.project(cMo.act(pts.object[i]), uv)) return 1e9;
    sum += (uv - pts.pixels[i]).norm();
  }
  return sum / static_cast<double>(pts.object.size());
}

/// b extrapolated one step further along a -> b.
Pose extrapolate(const Pose& a, const Pose& b) {
  Pose p;
  p.q = (b.q * (a.q.conjugate() * b.q)).normalized();
  p.t = 2 * b.t - a.t;
  return p;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

constexpr MotionModel kModels[3] = {MotionModel::ConstantVelocity, MotionModel::ConstantAcceleration, MotionModel::Interacting};

struct Scores {
  std::vector<double> held, naive, held3;
  std::vector<double> ahead1[3], ahead3[3];  // per motion model (cv, ca, imm)
  double track_s = 0, whole_s = 0, visp_s = 0;
  int frames = 0, detected = 0, visp_found = 0, found_with_visp = 0;
};

/// One path: the tracker with each motion model (the cv one timed), cv searching whole images
/// (timed), ViSP's detector alone (timed, and what it finds against what the tracker finds).
void runPath(const Path& path, int frames, const FootageTrackerOptions& options, Scores& s) {
  const TargetSpec tag = parseTargetSpec("apriltag:36h11:0.1:0");
  const TagRenderer renderer(tag, 0);
  const CameraModel cam(600.0, 1.0, 320.0, 240.0, LensDistortion(), 640, 480);
  std::vector<std::unique_ptr<FootageTracker>> trackers;
  for (MotionModel m : kModels) {
    FootageTrackerOptions o = options;
    o.filter.model = m;
    trackers.push_back(std::make_unique<FootageTracker>(tag, cam, o));
  }
  FootageTrackerOptions whole_options = options;
  whole_options.region = false;
  FootageTracker whole(tag, cam, whole_options);
  vpDetectorAprilTag visp(vpDetectorAprilTag::TAG_36h11);
  std::vector<Pose> measured;
  RenderOptions ro;
  ro.noise_sigma = 1.0;
  for (int k = 0; k < frames; ++k) {
    ro.seed = static_cast<std::uint64_t>(k + 1);
    CapturedFrame f;
    f.index = k;
    f.t_s = k / 30.0;
    f.image = renderer.render(cam, path.at(f.t_s), ro);
    auto t0 = Clock::now();
    const TrackedFrame t = trackers[0]->track(f);
    s.track_s += std::chrono::duration<double>(Clock::now() - t0).count();
    TrackedFrame by_model[3] = {t, trackers[1]->track(f), trackers[2]->track(f)};
    t0 = Clock::now();
    whole.track(f);
    s.whole_s += std::chrono::duration<double>(Clock::now() - t0).count();
    t0 = Clock::now();
    const bool visp_found = visp.detect(f.image);
    s.visp_s += std::chrono::duration<double>(Clock::now() - t0).count();
    ++s.frames;
    s.visp_found += visp_found ? 1 : 0;
    s.found_with_visp += visp_found && t.detected ? 1 : 0;
    if (!t.detected) continue;
    ++s.detected;
    // The points the tracker detected: the 0.1 m tag's corners (ViSP's order) and their pixels.
    const TargetPoints found{{{-0.05, -0.05, 0}, {0.05, -0.05, 0}, {0.05, 0.05, 0}, {-0.05, 0.05, 0}}, t.detected_px};
    if (t.prediction_error_px && t.constant_position_error_px && measured.size() >= 2) {
      s.held.push_back(*t.constant_position_error_px);
      s.naive.push_back(meanError(cam, extrapolate(measured[measured.size() - 2], measured.back()), found));
      for (int m = 0; m < 3; ++m) s.ahead1[m].push_back(by_model[m].prediction_error_px.value_or(1e9));
      if (measured.size() >= 3) {
        s.held3.push_back(meanError(cam, measured[measured.size() - 3], found));
        for (int m = 0; m < 3; ++m) s.ahead3[m].push_back(by_model[m].ahead_error_px.value_or(1e9));
      }
    }
    measured.push_back(*t.cMo);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string threads = bench::useOneThread();
  int frames = 150, seeds = 4;
  FootageTrackerOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) frames = std::max(10, std::atoi(argv[++i]));
    else if (a == "--seeds" && i + 1 < argc) seeds = std::max(1, std::atoi(argv[++i]));
    else if (a == "--accel" && i + 1 < argc) options.filter.cv.acceleration_sigma_m_s2 = std::atof(argv[++i]);
    else if (a == "--angular" && i + 1 < argc) options.filter.cv.angular_acceleration_sigma_rad_s2 = std::atof(argv[++i]);
    else if (a == "--jerk" && i + 1 < argc) options.filter.jerk_sigma_m_s3 = std::atof(argv[++i]);
    else if (a == "--angular-jerk" && i + 1 < argc) options.filter.angular_jerk_sigma_rad_s3 = std::atof(argv[++i]);
    else if (a == "--quiet" && i + 1 < argc) options.filter.quiet_acceleration_sigma_m_s2 = std::atof(argv[++i]);
    else {
      std::cerr << "usage: asv_bench_track [--frames N] [--seeds S] [--accel SIGMA] [--angular SIGMA] (cv) [--jerk SIGMA] [--angular-jerk SIGMA] (ca) "
                   "[--quiet SIGMA] (imm's cv)\n";
      return a == "--help" ? 0 : 2;
    }
  }
  std::printf("%d frames per path at 30 fps, 640x480, %d seeds per kind, %s\n\n", frames, seeds, threads.c_str());
  std::printf("Prediction: the target's points predicted before each frame against those detected in it, median of the mean px "
              "error (ratio to holding the pose measured 1 or 3 frames before, on the same frames)\n\n");
  std::printf("| paths | frames | held pose | naive constant velocity | cv, 1 ahead | ca, 1 ahead | imm, 1 ahead | held pose 3 frames old | "
              "cv, 3 ahead | ca, 3 ahead | imm, 3 ahead |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  Scores all[2];
  for (const bool sharp : {false, true}) {
    Scores& s = all[sharp ? 1 : 0];
    for (int seed = 1; seed <= seeds; ++seed) runPath(randomPath(static_cast<std::uint64_t>(seed), sharp), frames, options, s);
    const double held = median(s.held), held3 = median(s.held3);
    std::printf("| %s | %d | %.3f | %.3f (%.2fx) |", sharp ? "turning sharply" : "smooth", s.frames, held, median(s.naive), median(s.naive) / held);
    for (const auto& v : s.ahead1) std::printf(" %.3f (%.2fx) |", median(v), median(v) / held);
    std::printf(" %.3f |", held3);
    for (const auto& v : s.ahead3) std::printf(" %.3f (%.2fx) |", median(v), median(v) / held3);
    std::printf("\n");
  }
  std::printf("\nDetection and speed (one thread: detection, pose and the cv filter per frame)\n\n");
  std::printf("| paths | frames | found by ViSP's detector alone | found by asv track | of ViSP's, found by asv track | asv track (fps) | "
              "asv track, whole images (fps) | ViSP detector alone (fps) |\n|---|---|---|---|---|---|---|---|\n");
  for (const bool sharp : {false, true}) {
    const Scores& s = all[sharp ? 1 : 0];
    std::printf("| %s | %d | %d | %d | %.1f%% | %.0f | %.0f | %.0f |\n", sharp ? "turning sharply" : "smooth", s.frames, s.visp_found, s.detected,
                100.0 * s.found_with_visp / std::max(1, s.visp_found), s.frames / s.track_s, s.frames / s.whole_s, s.frames / s.visp_s);
  }
  return 0;
}
