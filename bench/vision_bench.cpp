// SPDX-License-Identifier: GPL-2.0-or-later
// Rendering and AprilTag detection at 640x480, one core, side by side: plain vpImageSimulator
// (asv renderer with supersample 1) against the anti-aliased render, and detection on clean and
// noisy (sigma = 2 gray levels) frames. Median of R frames. Usage: asv_bench_vision [--frames R]
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <random>
#include <string>

#include "vision/detector.h"
#include "vision/renderer.h"

using namespace asv;

namespace {
template <typename F>
double medianMs(int n, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f(i);
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
  int frames = 30;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) frames = std::max(1, std::atoi(argv[++i]));
    else {
      std::cerr << "usage: asv_bench_vision [--frames R]\n";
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
  std::cout << std::fixed << std::setprecision(2) << "| step (640x480, one core) | ms per frame | vs plain render |\n|---|---|---|\n"
            << "| render, vpImageSimulator (reference), no anti-aliasing | " << t_plain << " | 1.00 |\n"
            << "| render, vpImageSimulator (reference), 2x2 supersampled | " << t_ref_aa << " | " << t_ref_aa / t_plain << " |\n"
            << "| render, asv direct, no anti-aliasing | " << t_direct << " | " << t_direct / t_plain << " |\n"
            << "| render, asv direct, 2x2 supersampled | " << t_aa << " | " << t_aa / t_plain << " |\n"
            << "| detect (decimate 1), clean | " << t_det << " | " << t_det / t_plain << " |\n"
            << "| detect (decimate 1), noise sigma 2 | " << t_det_noise << " | " << t_det_noise / t_plain << " |\n"
            << "| detect (decimate 2), clean | " << t_det2 << " | " << t_det2 / t_plain << " |\n"
            << "| detect (decimate 2), noise sigma 2 | " << t_det2_noise << " | " << t_det2_noise / t_plain << " |\n"
            << "| detect (decimate 2, quad_sigma 0.8), clean | " << t_det2q << " | " << t_det2q / t_plain << " |\n"
            << "| detect (decimate 2, quad_sigma 0.8), noise sigma 2 | " << t_det2q_noise << " | " << t_det2q_noise / t_plain << " |\n";
  return 0;
}
