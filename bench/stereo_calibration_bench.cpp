// SPDX-License-Identifier: GPL-2.0-or-later
// Stereo calibration from real image pairs, asv beside OpenCV in one run, on J.-Y. Bouguet's pairs
// (OpenCV's stereo sample, Debian's opencv-doc; Bouguet's toolbox: baseline 99.80 mm):
//   - OpenCV's pipeline: findChessboardCorners + cornerSubPix (11x11), calibrateCamera per camera,
//     stereoCalibrate with them as the guess;
//   - asv on its own corners (findChessboardCornersSB) and on OpenCV's corners;
//   - held-out pairs: each pair left out, the rest calibrated, its corners reconstructed, the RMS
//     error of its square edges against the square size; with each pipeline's own corners, and
//     with the held-out pair's corners fixed so that the rigs alone are compared;
//   - time of each calibration.
// Usage: asv_bench_stereo_calibration [DATA_DIR] [--json]
#include <chrono>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>

#include "servo/stereo_images.h"

namespace {
using namespace asv;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Row {
  std::string name;
  double baseline_mm = 0, rms_px = 0, time_ms = 0;
};

template <class F>
double timeMs(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// Median and worst over the folds of the held-out pair's square-edge RMS through `rig_of(rest)`
/// on `corners_of(k)`'s corners.
struct Folds {
  std::vector<double> asv_own, opencv_own, asv_fixed, opencv_fixed;
};

Folds heldOut(const std::vector<StereoView>& sb, const std::vector<StereoView>& classic, const StereoCalibrationOptions& o, double edge) {
  Folds f;
  for (std::size_t k = 0; k < sb.size(); ++k) {
    std::vector<StereoView> rest_sb, rest_cl;
    for (std::size_t j = 0; j < sb.size(); ++j) {
      if (j == k) continue;
      rest_sb.push_back(sb[j]);
      rest_cl.push_back(classic[j]);
    }
    const StereoCalibration a = calibrateStereo(rest_sb, o);
    const StereoRig rig_a(a.camera1, a.camera2, a.c2Mc1);
    const OpenCvStereoCalibration c = openCvStereoCalibrate(rest_cl, o);
    const StereoRig rig_c(c.camera1, c.camera2, c.c2Mc1);
    f.asv_own.push_back(boardErrors(sb[k].object, reconstructCorners(rig_a, sb[k]), edge).square_edge_rms_mm);
    f.opencv_own.push_back(boardErrors(classic[k].object, reconstructCorners(rig_c, classic[k]), edge).square_edge_rms_mm);
    // The same corners (asv's) through both rigs.
    f.asv_fixed.push_back(f.asv_own.back());
    f.opencv_fixed.push_back(boardErrors(sb[k].object, reconstructCorners(rig_c, sb[k]), edge).square_edge_rms_mm);
  }
  return f;
}

/// The pairs of `b` whose index is in `a`, in a's order (both detectors must have found them).
std::vector<StereoView> sameIndices(const std::vector<StereoView>& a, const std::vector<StereoView>& b) {
  std::vector<StereoView> out;
  for (const StereoView& v : a) {
    for (const StereoView& w : b) {
      if (w.index == v.index) out.push_back(w);
    }
  }
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  std::string dir = ASV_OPENCV_SAMPLES_DIR;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0) json = true;
    else dir = argv[i];
  }
  try {
    const TargetSpec spec = parseTargetSpec("chessboard:9x6:0.030");
    StereoImageSet sb = loadStereoPairs(dir + "/left%02d.jpg", dir + "/right%02d.jpg", spec, ChessboardCorners::SectorBased);
    StereoImageSet cl = loadStereoPairs(dir + "/left%02d.jpg", dir + "/right%02d.jpg", spec, ChessboardCorners::Classic);
    StereoCalibrationOptions o;
    o.width1 = o.width2 = sb.width1;
    o.height1 = o.height2 = sb.height1;
    StereoCalibration asv_sb, asv_cl;
    OpenCvStereoCalibration cv_cl;
    std::vector<Row> rows;
    rows.push_back({"asv, its own corners (SB)", 0, 0, timeMs([&] { asv_sb = calibrateStereo(sb.views, o); })});
    const std::vector<StereoView> used_sb = viewsAsUsed(sb.views, asv_sb);
    rows.push_back({"asv, OpenCV's corners", 0, 0, timeMs([&] { asv_cl = calibrateStereo(cl.views, o); })});
    const std::vector<StereoView> used_cl = viewsAsUsed(cl.views, asv_cl);
    rows.push_back({"OpenCV pipeline (classic corners)", 0, 0, timeMs([&] { cv_cl = openCvStereoCalibrate(used_cl, o); })});
    rows[0].baseline_mm = asv_sb.c2Mc1.t.norm() * 1e3;
    rows[0].rms_px = asv_sb.rms_px;
    rows[1].baseline_mm = asv_cl.c2Mc1.t.norm() * 1e3;
    rows[1].rms_px = asv_cl.rms_px;
    rows[2].baseline_mm = cv_cl.c2Mc1.t.norm() * 1e3;
    rows[2].rms_px = cv_cl.rms_px;
    const std::vector<StereoView> both_sb = sameIndices(used_cl, used_sb), both_cl = sameIndices(both_sb, used_cl);
    const Folds f = heldOut(both_sb, both_cl, o, targetEdge(spec));
    nlohmann::json j;
    j["data"] = dir;
    j["pairs_used"] = {{"sb", used_sb.size()}, {"classic", used_cl.size()}, {"folds", both_sb.size()}};
    j["bouguet_baseline_mm"] = 99.80;
    for (const Row& r : rows) {
      j["calibrations"].push_back({{"name", r.name}, {"baseline_mm", r.baseline_mm}, {"baseline_vs_bouguet_percent", 100.0 * (r.baseline_mm / 99.80 - 1.0)},
                                   {"reprojection_rms_px", r.rms_px}, {"time_ms", r.time_ms}});
    }
    j["held_out_square_edge_rms_mm"] = {
        {"asv_own_corners", {{"median", median(f.asv_own)}, {"worst", *std::max_element(f.asv_own.begin(), f.asv_own.end())}}},
        {"opencv_own_corners", {{"median", median(f.opencv_own)}, {"worst", *std::max_element(f.opencv_own.begin(), f.opencv_own.end())}}},
        {"fixed_corners_asv_rig", {{"median", median(f.asv_fixed)}, {"worst", *std::max_element(f.asv_fixed.begin(), f.asv_fixed.end())}}},
        {"fixed_corners_opencv_rig", {{"median", median(f.opencv_fixed)}, {"worst", *std::max_element(f.opencv_fixed.begin(), f.opencv_fixed.end())}}}};
    if (json) {
      std::printf("%s\n", j.dump(2).c_str());
      return 0;
    }
    std::printf("Stereo calibration on %s (%zu pairs with SB corners, %zu with classic; Bouguet: 99.80 mm)\n\n", dir.c_str(), used_sb.size(), used_cl.size());
    std::printf("| calibration | baseline (mm) | vs Bouguet | reprojection RMS (px) | time (ms) |\n|---|---|---|---|---|\n");
    for (const Row& r : rows) std::printf("| %s | %.2f | %+.2f%% | %.6f | %.1f |\n", r.name.c_str(), r.baseline_mm, 100.0 * (r.baseline_mm / 99.80 - 1.0), r.rms_px, r.time_ms);
    std::printf("\nHeld-out pairs (%zu folds), RMS error of the square edges against 30 mm:\n\n| corners, rig | median (mm) | worst (mm) |\n|---|---|---|\n", both_sb.size());
    for (const auto& [name, v] : {std::pair{"each pipeline's own: asv (SB corners)", f.asv_own}, std::pair{"each pipeline's own: OpenCV (classic corners)", f.opencv_own},
                                  std::pair{"asv's corners fixed: asv's rig", f.asv_fixed}, std::pair{"asv's corners fixed: OpenCV's rig", f.opencv_fixed}}) {
      std::printf("| %s | %.3f | %.3f |\n", name, median(v), *std::max_element(v.begin(), v.end()));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "asv_bench_stereo_calibration: %s\n", e.what());
    return 1;
  }
  return 0;
}
