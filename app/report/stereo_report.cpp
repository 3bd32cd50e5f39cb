// SPDX-License-Identifier: GPL-2.0-or-later
#include "report/stereo_report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>

#include "numerics/statistics.h"
#include "report/plot.h"
#include "stereo/absolute_orientation.h"

namespace asv::app::report {
namespace {

/// camera's residuals at its measured pixels; returns the arrow scale that makes the median 12 px.
double writeResiduals(const std::string& file, const StereoCalibration& c, const std::vector<StereoView>& views, int camera) {
  std::ofstream f = openOut(file);
  f << "u_px,v_px,du_px,dv_px,pair\n";
  std::vector<double> norms;
  for (std::size_t k = 0; k < views.size(); ++k) {
    const std::vector<Eigen::Vector2d>& px = camera == 1 ? views[k].pixels1 : views[k].pixels2;
    const std::vector<Eigen::Vector2d>& e = camera == 1 ? c.pairs[k].residuals1 : c.pairs[k].residuals2;
    for (std::size_t i = 0; i < px.size(); ++i) {
      f << px[i].x() << "," << px[i].y() << "," << e[i].x() << "," << e[i].y() << "," << views[k].index << "\n";
      norms.push_back(e[i].norm());
    }
  }
  const double median = finiteQuantile(norms, 0.5);
  return median > 0 ? 12.0 / median : 1.0;
}

/// The worst held-out pair's points in its board's frame (absolute orientation onto the ideal grid).
const HeldOutPair* writeWorstBoard(const std::string& file, const std::vector<HeldOutPair>& folds) {
  const auto worst = std::max_element(folds.begin(), folds.end(), [](const HeldOutPair& a, const HeldOutPair& b) {
    return a.asv.square_edge_rms_mm < b.asv.square_edge_rms_mm;
  });
  if (worst == folds.end()) return nullptr;
  std::vector<Eigen::Vector3d> a, b;
  for (std::size_t i = 0; i < worst->object.size(); ++i) {
    if (!worst->points_m[i].allFinite()) continue;
    a.push_back(worst->object[i]);
    b.push_back(worst->points_m[i]);
  }
  if (a.size() < 3) return nullptr;
  const Pose oMc1 = absoluteOrientation(a, b).bMa.inverse();
  std::ofstream f = openOut(file);
  f << "x_mm,y_mm,dx_mm,dy_mm,dz_mm\n";
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Eigen::Vector3d d = (oMc1.act(b[i]) - a[i]) * 1e3;
    f << a[i].x() * 1e3 << "," << a[i].y() * 1e3 << "," << d.x() << "," << d.y() << "," << d.z() << "\n";
  }
  return &*worst;
}

std::string residualPlot(Plotter& plots, const std::string& dir, int camera, const CameraModel& cam, double scale) {
  const std::string n = std::to_string(camera);
  return plots.plot("residuals" + n, "set title 'Camera " + n + ": reprojection residuals (arrows x" + std::to_string(static_cast<int>(scale)) +
                                         ")'\nset xlabel 'u (px)'\nset ylabel 'v (px)'\nset xrange [0:" + std::to_string(cam.width()) +
                                         "]\nset yrange [" + std::to_string(cam.height()) + ":0]\nset size ratio -1\nunset key\n"
                                         "plot '" + dir + "/residuals" + n + ".csv' using 1:2:($3*" + std::to_string(scale) + "):($4*" +
                                         std::to_string(scale) + ") with vectors head size 3,20 lw 1\n");
}
}  // namespace

void writeStereoReport(const std::string& dir, const StereoCalibration& c, const std::vector<StereoView>& views,
                       const std::vector<HeldOutPair>& folds, const nlohmann::json& summary) {
  std::filesystem::create_directories(dir);
  const double s1 = writeResiduals(dir + "/residuals1.csv", c, views, 1), s2 = writeResiduals(dir + "/residuals2.csv", c, views, 2);
  {
    std::ofstream f = openOut(dir + "/pairs.csv");
    f << "pair,camera 1 RMS (px),camera 2 RMS (px)\n";
    for (const StereoPairResult& p : c.pairs) f << p.index << "," << p.rms1_px << "," << p.rms2_px << "\n";
  }
  const HeldOutPair* worst = writeWorstBoard(dir + "/worst_board.csv", folds);
  Plotter plots(dir);
  const std::string p1 = residualPlot(plots, dir, 1, c.camera1, s1), p2 = residualPlot(plots, dir, 2, c.camera2, s2);
  const std::string bars = plots.plot("pairs", "set title 'Reprojection RMS per pair'\nset ylabel 'px'\nset style data histograms\n"
                                               "set style histogram clustered\nset style fill solid 0.7\nset yrange [0:*]\n"
                                               "plot '" + dir + "/pairs.csv' using 2:xtic(1), '' using 3\n");
  std::string board = "(no held-out pair)";
  if (worst) {
    board = plots.plot("worst_board", "set title 'Held-out pair " + std::to_string(worst->index) + ": reconstructed corners against the ideal grid (errors x100)'\n"
                                      "set xlabel 'x on the board (mm)'\nset ylabel 'y (mm)'\nset size ratio -1\n"
                                      "plot '" + dir + "/worst_board.csv' using 1:2 with points pt 7 ps 0.8 title 'ideal', '' using 1:2:($3*100):($4*100) "
                                      "with vectors lw 2 title 'reconstructed - ideal (x100, in plane)'\n");
  }
  std::ofstream md = openOut(dir + "/report.md");
  md << std::setprecision(4);
  md << "# Stereo calibration\n\n| | asv | OpenCV stereoCalibrate (same corners) |\n|---|---|---|\n"
     << "| baseline (mm) | " << summary["baseline_mm"].get<double>() << " ± " << summary["uncertainty"]["baseline_mm"].get<double>() << " | "
     << summary["opencv"]["baseline_mm"].get<double>() << " |\n"
     << "| reprojection RMS (px) | " << summary["joint_rms_px"].get<double>() << " | " << summary["opencv"]["reprojection_rms_px"].get<double>() << " |\n";
  if (summary.contains("cross_validation")) {
    const nlohmann::json& cv = summary["cross_validation"];
    md << "| held out: square edges, median (mm) | " << cv["median_square_edge_rms_mm"].get<double>() << " | "
       << cv["opencv_median_square_edge_rms_mm"].get<double>() << " |\n| held out: worst pair (mm) | " << cv["worst_square_edge_rms_mm"].get<double>()
       << " | " << cv["opencv_worst_square_edge_rms_mm"].get<double>() << " |\n";
  }
  md << "\n" << summary["pairs_used"].get<std::size_t>() << " pairs used, " << summary["pairs_skipped"].size() << " skipped, "
     << summary["refused"].size() << " refused (summary.json lists them with the reasons).\n\n## Residuals\n\n" << p1 << "\n\n" << p2
     << "\n\n## Per pair\n\n" << bars << "\n\n## The worst held-out pair\n\n" << board << "\n" << plots.failuresMarkdown();
  std::ofstream(dir + "/summary.json") << summary.dump(2) << "\n";
}

}  // namespace asv::app::report
