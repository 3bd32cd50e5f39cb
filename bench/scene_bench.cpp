// SPDX-License-Identifier: GPL-2.0-or-later
// The realistic scene's renderer (lib/vision/scene.h) on one thread, as the servo loop uses it: the
// default scenario's cameras, the target tag at the desired pose (0.35 m) and at the start pose, the
// region the camera loop draws around the tag (a quarter of the tag's box of margin), and the whole
// image binned by 4 (the survey). Median of R renders each, ms and ns per pixel. With --dump DIR it
// also writes each render as PGM (to compare two builds pixel for pixel).
// --without LIST (photos, distractors, vignetting, light, noise) drops parts of the scene, to see what
// each costs.
// Usage: asv_bench_scene [--config FILE] [--renders R] [--dump DIR] [--without LIST]
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <visp3/io/vpImageIo.h>

#include "numerics/timing.h"
#include "one_thread.h"
#include "sim/scenario.h"
#include "vision/detector.h"
#include "vision/scene.h"

using namespace asv;

int main(int argc, char** argv) {
  std::string config = std::string(ASV_SOURCE_DIR) + "/config/scenario/default.yaml", dump;
  int renders = 60;
  std::set<std::string> without;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--config" && i + 1 < argc) config = argv[++i];
    else if (a == "--renders" && i + 1 < argc) renders = std::max(1, std::atoi(argv[++i]));
    else if (a == "--dump" && i + 1 < argc) dump = argv[++i];
    else if (a == "--without" && i + 1 < argc) {
      std::stringstream list(argv[++i]);
      for (std::string part; std::getline(list, part, ',');) {
        if (part != "photos" && part != "distractors" && part != "vignetting" && part != "light" && part != "noise") {
          std::cerr << "asv_bench_scene: --without takes photos, distractors, vignetting, light, noise; got '" << part << "'\n";
          return 2;
        }
        without.insert(part);
      }
    }
    else {
      std::cerr << "usage: asv_bench_scene [--config FILE] [--renders R] [--dump DIR] [--without LIST]\n";
      return 2;
    }
  }
  try {
    std::cout << bench::useOneThread() << "\n";
    const Scenario s = loadScenario(config);
    if (!s.realistic) {
      std::cerr << config << ": the scenario has no render.scene\n";
      return 2;
    }
    std::cout << "scenario " << s.name << ", " << renders << " renders per case, median\n\n";
    std::cout << "| camera | pose | region (px) | ms | ns per px |\n|---|---|---|---|---|\n";
    const Pose eMo_start = (s.robot.forwardKinematics(s.q0)).inverse() * s.rMo;
    for (int c = 1; c <= 2; ++c) {
      const CameraModel& cam = c == 1 ? s.camera1 : s.camera2;
      const Pose& eMc = c == 1 ? s.eMc1_true : s.eMc2_true;
      SceneOptions so = s.scene_options;
      if (without.count("photos")) so.photos.clear();
      if (without.count("distractors")) so.distractors.clear();
      if (without.count("vignetting")) so.vignetting = 0;
      if (without.count("light")) so.gradient_per_m = 0;
      const SceneRenderer r(cam, s.tag_id, s.tag_size_m, so);
      const Pose eMo_goal = s.eMc1_true * s.cdMo;
      for (int p = 0; p < 2; ++p) {
        SceneFrame f;
        f.cMo = {eMc.inverse() * (p == 0 ? eMo_goal : eMo_start)};
        f.noise_sigma = without.count("noise") ? 0.0 : s.render.noise_sigma;
        f.seed = 7;
        f.time_s = 1.0;
        // The tag's box and the loop's region around it (a quarter of its size of margin).
        Eigen::AlignedBox2d box;
        const double h = 0.5 * s.tag_size_m;
        for (const Eigen::Vector2d& l : {Eigen::Vector2d(-h, -h), Eigen::Vector2d(h, -h), Eigen::Vector2d(h, h), Eigen::Vector2d(-h, h)}) {
          Eigen::Vector2d uv;
          if (cam.project(f.cMo[0].act(Eigen::Vector3d(l.x(), l.y(), 0)), uv)) box.extend(uv);
        }
        const Eigen::Vector2d m = (0.25 * box.sizes()).cwiseMax(Eigen::Vector2d(24, 24));
        const int x0 = std::max(0, static_cast<int>(box.min().x() - m.x())), y0 = std::max(0, static_cast<int>(box.min().y() - m.y()));
        const int x1 = std::min(cam.width(), static_cast<int>(box.max().x() + m.x()) + 1), y1 = std::min(cam.height(), static_cast<int>(box.max().y() + m.y()) + 1);
        vpImage<unsigned char> I(static_cast<unsigned>(cam.height()), static_cast<unsigned>(cam.width()), 0);
        const double ms = 1e3 * medianSeconds(renders, [&](int) { r.render(f, 1, x0, y0, x1, y1, I); });
        const double px = static_cast<double>(x1 - x0) * (y1 - y0);
        std::cout << "| " << c << " | " << (p == 0 ? "goal" : "start") << " | " << (x1 - x0) << " x " << (y1 - y0) << " | " << std::fixed << std::setprecision(3) << ms << " | "
                  << std::setprecision(1) << 1e6 * ms / px << " |\n";
        // The same region drawn as the loop draws a tracked tag's: only the pixels the detector
        // reads (the decimated grid, the bands the edges are refined in, the decoder's cells) for
        // corners predicted within 3 px, at the loop's decimation. The mask's build, then the draw.
        {
          const int rx0 = x0 / 8 * 8, ry0 = y0 / 8 * 8;
          const int dec = static_cast<int>(std::clamp(std::floor(0.8 * box.sizes().maxCoeff() / 48.0), std::max(1.0, s.detector_decimate), 4.0));
          std::vector<Eigen::Vector2d> corners;
          for (const Eigen::Vector2d& l : {Eigen::Vector2d(-h, -h), Eigen::Vector2d(h, -h), Eigen::Vector2d(h, h), Eigen::Vector2d(-h, h)}) {
            Eigen::Vector2d uv;
            cam.project(f.cMo[0].act(Eigen::Vector3d(l.x(), l.y(), 0)), uv);
            corners.push_back(uv);
          }
          PixelMask mask;
          const double ms_mask = 1e3 * medianSeconds(renders, [&](int) {
            mask.reset(rx0, ry0, x1 - rx0, y1 - ry0);
            mask.addGrid(rx0, ry0, dec);
            addAprilTagReads(mask, corners, dec, 3.0);
          });
          const double ms_sparse = 1e3 * medianSeconds(renders, [&](int) { r.renderPixels(f, mask, I); });
          const double n = static_cast<double>(mask.count());
          std::cout << "| " << c << " | " << (p == 0 ? "goal" : "start") << ", sparse (decimation " << dec << ") | " << static_cast<long>(n) << " px of "
                    << static_cast<long>(px) << " | " << std::setprecision(3) << ms_sparse << " + mask " << ms_mask << " | " << std::setprecision(1) << 1e6 * ms_sparse / n
                    << " |\n";
        }
        vpImage<unsigned char> small;
        const int W4 = (cam.width() + 3) / 4, H4 = (cam.height() + 3) / 4;
        const double ms4 = 1e3 * medianSeconds(renders, [&](int) { r.render(f, 4, 0, 0, W4, H4, small); });
        std::cout << "| " << c << " | " << (p == 0 ? "goal" : "start") << ", binned 4 | " << W4 << " x " << H4 << " | " << std::setprecision(3) << ms4 << " | "
                  << std::setprecision(1) << 1e6 * ms4 / (static_cast<double>(W4) * H4) << " |\n";
        if (!dump.empty()) {
          const std::string stem = dump + "/c" + std::to_string(c) + (p == 0 ? "_goal" : "_start");
          vpImageIo::write(I, stem + ".pgm");
          vpImageIo::write(small, stem + "_bin4.pgm");
        }
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "asv_bench_scene: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
