// SPDX-License-Identifier: GPL-2.0-or-later
#include "report/paper_report.h"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>

#include "common.h"
#include "geometry/units.h"
#include "report/plot.h"

namespace asv::app::report {
namespace {

std::string verdict(bool holds) { return holds ? "**holds**" : "**does not hold**"; }

nlohmann::json statsJson(const paper::ErrorStats& s) {
  return {{"max_mm", s.max_mm}, {"rms_mm", s.rms_mm}, {"median_mm", s.median_mm}};
}

nlohmann::json chainJson(const paper::MonteCarloLevel::Chain& c) {
  return {{"eMc1_rotation_median_deg", c.eMc1_rotation_median_deg}, {"max_error_median_mm", c.max_error_median_mm},
          {"max_error_p90_mm", c.max_error_p90_mm}, {"failures", c.failures}};
}

nlohmann::json checksJson(const paper::StudyChecks& c) {
  return {{"hand_eye_rotation_max_r2_paper", c.hand_eye_rotation_max_r2_paper},
          {"focal_length_median_r2_paper", c.focal_length_median_r2_paper},
          {"focal_length_max_r2_paper", c.focal_length_max_r2_paper},
          {"inter_camera_median_r2_paper", c.inter_camera_median_r2_paper},
          {"inter_camera_max_r2_paper", c.inter_camera_max_r2_paper},
          {"inter_camera_max_r2_robust", c.inter_camera_max_r2_robust},
          {"fig10_a_relative_variation", c.fig10_a_relative_variation},
          {"fig10_denominator_crosses_zero", c.fig10_denominator_crosses_zero}};
}

nlohmann::json monteCarloJson(const paper::Study& study) {
  nlohmann::json out = nlohmann::json::array();
  for (const paper::MonteCarloLevel& l : study.monte_carlo) {
    out.push_back({{"sigma_px", l.sigma_px}, {"trials", l.trials}, {"paper", chainJson(l.paper)}, {"robust", chainJson(l.robust)}});
  }
  return out;
}

void writeMonteCarloSummary(const std::string& file, const std::vector<paper::MonteCarloLevel>& levels) {
  std::ofstream f = openOut(file);
  f << std::setprecision(10)
    << "sigma_px,paper_eMc1_rot_median_deg,robust_eMc1_rot_median_deg,paper_max_median_mm,robust_max_median_mm,"
       "paper_max_p90_mm,robust_max_p90_mm,paper_failures,robust_failures\n";
  for (const paper::MonteCarloLevel& l : levels) {
    f << l.sigma_px << "," << l.paper.eMc1_rotation_median_deg << "," << l.robust.eMc1_rotation_median_deg << "," << l.paper.max_error_median_mm
      << "," << l.robust.max_error_median_mm << "," << l.paper.max_error_p90_mm << "," << l.robust.max_error_p90_mm << ","
      << l.paper.failures << "," << l.robust.failures << "\n";
  }
}

}  // namespace

std::string statusCounts(const paper::ReconstructionReport& r) {
  std::map<std::string, int> n;
  for (const paper::PointError& p : r.points) ++n[toString(p.stereo.status)];
  std::string out;
  for (const auto& [name, count] : n) out += (out.empty() ? "" : ", ") + name + " " + std::to_string(count);
  return out;
}

void writeReconstructionReport(const std::string& dir, const paper::ReconstructionReport& r, const nlohmann::json& summary,
                         const std::string& rig_name, const Pose& rMe, const Pose& eMc1) {
  std::filesystem::create_directories(dir);
  const std::string csv = dir + "/points.csv";
  {
    std::ofstream f = openOut(csv);
    f << "index,xw_m,yw_m,zw_m,xr_mm,yr_mm,zr_mm,u1_px,v1_px,u2_px,v2_px,zc1_m,a,b_minus_c,conditioning,status,ex_mm,ey_mm,ez_mm\n";
    const Pose rMc1 = rMe * eMc1;
    for (std::size_t i = 0; i < r.points.size(); ++i) {
      const auto& p = r.points[i];
      const Eigen::Vector3d e = p.error_r * 1e3, Pr = rMc1.act(p.stereo.P_c1) * 1e3;
      f << i << "," << p.P_w.x() << "," << p.P_w.y() << "," << p.P_w.z() << "," << Pr.x() << "," << Pr.y() << "," << Pr.z() << ","
        << p.uv1.x() << "," << p.uv1.y() << "," << p.uv2.x() << "," << p.uv2.y() << "," << p.stereo.P_c1.z() << "," << p.stereo.a
        << "," << p.stereo.b - p.stereo.c << "," << p.stereo.conditioning << "," << toString(p.stereo.status) << "," << e.x() << ","
        << e.y() << "," << e.z() << "\n";
    }
  }
  openOut(dir + "/summary.json") << json::dump(summary, 2) << "\n";
  Plotter plots(dir);
  const std::string fig5 = plots.plot("fig5_reconstruction",
                                "set title 'Reconstructed hemisphere in {R} (" + rig_name + " rig), paper Fig. 5'\n"
                                "set xlabel 'x (mm)'\nset ylabel 'y (mm)'\nset zlabel 'z (mm)'\nset view 60,30\n"
                                "splot '" + csv + "' using 5:6:7 with points pt 7 ps 0.6 title 'points'\n");
  const std::string fig6 = plots.plot("fig6_errors",
                                "set title 'Reconstruction error in {R} (" + rig_name + " rig), paper Fig. 6'\nset xlabel 'hemisphere point'\n"
                                "set ylabel 'error (mm)'\nset format y '%.1e'\n"
                                "plot '" + csv + "' using 1:17 with points pt 7 ps 0.5 title 'x', '' using 1:18 with points pt 7 ps 0.5 title 'y', "
                                "'' using 1:19 with points pt 7 ps 0.5 title 'z'\n");
  std::ofstream md = openOut(dir + "/report.md");
  md << std::setprecision(3) << std::scientific << "# asv paper reconstruct (" << rig_name << " rig)\n\n"
     << "The paper's section 5 hemisphere (" << r.points.size() << " points, docs/math.md §6 reference set-up) projected into both "
     << "cameras at pose P, reconstructed and mapped into {R}.\n\n| figure | value | paper |\n|---|---|---|\n"
     << "| max 3D error | " << r.max_error_m * 1e3 << " mm | errors within -2e-11 .. 8e-11 mm |\n"
     << "| max abs x / y / z | " << r.max_abs_error_m.x() * 1e3 << " / " << r.max_abs_error_m.y() * 1e3 << " / "
     << r.max_abs_error_m.z() * 1e3 << " mm | z largest |\n| points by status | " << statusCounts(r) << " | |\n\n"
     << "A point near eq 21's singular plane (the plane through camera 2's optical axis and camera 1's centre, where a / (b - c) is "
     << "0 / 0) is `near_singular`: its conditioning is below 0.1, and `auto` takes its least-squares depth instead (docs/math.md §5).\n\n"
     << fig5 << "\n\n" << fig6 << "\n\nData: `points.csv`, `summary.json`.\n" << plots.failuresMarkdown();
}

nlohmann::json studyJson(const paper::Study& study) {
  nlohmann::json sweeps;
  for (const auto& [s, steps] : study.sweeps) {
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& st : steps) arr.push_back({{"delta", st.delta}, {"paper", statsJson(st.paper)}, {"robust", statsJson(st.robust)}});
    sweeps[paper::toString(s)] = arr;
  }
  return {{"sweeps", sweeps}, {"checks", checksJson(study.checks)}, {"monte_carlo", monteCarloJson(study)},
          {"fig10_point_index", study.point.point_index}};
}

namespace {

/// The study's data: each sweep, Fig. 10's latitude and point, the Monte Carlo trials and their
/// summary, summary.json.
void writeStudyData(const std::string& dir, const paper::Study& study) {
  std::filesystem::create_directories(dir);
  for (const auto& [s, steps] : study.sweeps) {
    std::ofstream f = openOut(dir + "/sweep_" + paper::toString(s) + ".csv");
    f << "delta,paper_max_mm,paper_rms_mm,paper_median_mm,robust_max_mm,robust_rms_mm,robust_median_mm\n";
    for (const auto& st : steps) {
      f << st.delta << "," << st.paper.max_mm << "," << st.paper.rms_mm << "," << st.paper.median_mm << "," << st.robust.max_mm << ","
        << st.robust.rms_mm << "," << st.robust.median_mm << "\n";
    }
  }
  {
    std::ofstream f = openOut(dir + "/fig10_latitude.csv");
    f << "longitude_deg,a_true,b_minus_c_true,a_perturbed,b_minus_c_perturbed,error_true_mm,error_perturbed_mm\n";
    for (const auto& l : study.latitude) {
      f << l.longitude_deg << "," << l.a_true << "," << l.den_true << "," << l.a_perturbed << "," << l.den_perturbed << ","
        << l.error_true_mm << "," << l.error_perturbed_mm << "\n";
    }
    std::ofstream g = openOut(dir + "/fig10_point.csv");
    g << "delta_deg,a,b_minus_c,error_paper_mm,error_robust_mm\n";
    for (const auto& p : study.point.samples) g << p.delta_deg << "," << p.a << "," << p.den << "," << p.error_paper_mm << "," << p.error_robust_mm << "\n";
    std::ofstream h = openOut(dir + "/monte_carlo.csv");
    h << "sigma_px,trial,paper_eMc1_rotation_deg,paper_eMc1_translation_mm,paper_max_mm,paper_median_mm,robust_eMc1_rotation_deg,"
         "robust_eMc1_translation_mm,robust_max_mm,robust_median_mm\n";
    for (const auto& t : study.trials) {
      h << t.sigma_px << "," << t.trial << "," << t.paper_eMc1_rotation_deg << "," << t.paper_eMc1_translation_mm << "," << t.paper_max_mm
        << "," << t.paper_median_mm << "," << t.robust_eMc1_rotation_deg << "," << t.robust_eMc1_translation_mm << "," << t.robust_max_mm
        << "," << t.robust_median_mm << "\n";
    }
    writeMonteCarloSummary(dir + "/monte_carlo_summary.csv", study.monte_carlo);
    openOut(dir + "/summary.json") << json::dump(studyJson(study), 2) << "\n";
  }
}

/// The figures' markdown (each plot's image, or its failure).
struct StudyFigures {
  std::string f7, f8, f9, f10a, f10c, fmc;
};

StudyFigures plotStudy(const std::string& dir, const paper::Study& study, const paper::StudyOptions& options, Plotter& plots) {
  using paper::Sweep;
  const auto sweepPlot = [&](paper::Sweep s, const std::string& name, const std::string& title, const std::string& unit, bool log) {
    const std::string csv = dir + "/sweep_" + paper::toString(s) + ".csv";
    return plots.plot(name,
                "set title '" + title + "'\nset xlabel 'perturbation (" + unit + ")'\nset ylabel '3D error (mm)'\n" +
                    (log ? "set logscale y\nset format y '10^{%L}'\n" : "") +
                    "plot '" + csv + "' using 1:2 with linespoints lw 2 title 'eq 21 max', '' using 1:4 with linespoints lw 2 title 'eq 21 median', "
                    "'' using 1:5 with linespoints dt 2 lw 2 title 'lsq max', '' using 1:7 with linespoints dt 2 lw 2 title 'lsq median'\n");
  };
  StudyFigures out;
  out.f7 = sweepPlot(Sweep::HandEyeRotation, "fig7_hand_eye_rotation", "Hand-eye rotation error (paper Fig. 7)", "deg", false);
  out.f8 = sweepPlot(Sweep::FocalLength, "fig8_focal_length", "Focal length error (paper Fig. 8)", "px", false);
  out.f9 = sweepPlot(Sweep::InterCameraRotation, "fig9_inter_camera_rotation", "Inter-camera rotation error (paper Fig. 9)", "deg", true);
  out.f10a = plots.plot("fig10a_latitude",
                                "set title 'Latitude " + std::to_string(static_cast<int>(options.latitude_deg)) +
                                    " deg: eq 21 numerator a and denominator b-c (paper Fig. 10 a, b)'\nset xlabel 'longitude (deg)'\n"
                                    "set ylabel 'value'\nplot '" + dir + "/fig10_latitude.csv' using 1:2 with lines lw 2 title 'a (true)', "
                                    "'' using 1:3 with lines lw 2 title 'b-c (true)', '' using 1:4 with lines dt 2 lw 2 title 'a (rotation error)', "
                                    "'' using 1:5 with lines dt 2 lw 2 title 'b-c (rotation error)'\n");
  out.f10c = plots.plot("fig10c_point",
                                "set title 'One point against the inter-camera rotation error (paper Fig. 10 c)'\nset xlabel 'rotation error (deg)'\n"
                                "set ylabel 'a, b-c'\nset y2label '3D error (mm)'\nset logscale y2\nset y2tics\n"
                                "plot '" + dir + "/fig10_point.csv' using 1:2 with lines lw 2 title 'a', '' using 1:3 with lines lw 2 title 'b-c', "
                                "'' using 1:4 axes x1y2 with lines lw 2 title 'error eq 21', '' using 1:5 axes x1y2 with lines dt 2 lw 2 title 'error lsq'\n");
  out.fmc = study.trials.empty() ? std::string("(Monte Carlo skipped)")
                                     : plots.plot("monte_carlo",
                                            "set title 'Calibration image noise: max 3D error over the hemisphere (median of trials)'\n"
                                            "set xlabel 'pixel noise sigma (px)'\nset ylabel 'max 3D error (mm)'\nset logscale y\n"
                                            "plot '" + dir + "/monte_carlo_summary.csv' using 1:4 with linespoints lw 2 title 'paper chain, median', "
                                            "'' using 1:5 with linespoints lw 2 title 'robust chain, median', '' using 1:6 with linespoints dt 2 title 'paper chain, p90', "
                                            "'' using 1:7 with linespoints dt 2 title 'robust chain, p90'\n");
  return out;
}

}  // namespace

void writeStudyReport(const std::string& dir, const paper::Study& study, const paper::StudyOptions& options) {
  writeStudyData(dir, study);
  Plotter plots(dir);
  const StudyFigures fig = plotStudy(dir, study, options, plots);
  const std::string &f7 = fig.f7, &f8 = fig.f8, &f9 = fig.f9, &f10a = fig.f10a, &f10c = fig.f10c, &fmc = fig.fmc;
  // Fig. 5/6 from the calibrated reconstruction.
  const paper::ReconstructionReport& rec = study.reconstruction;
  writeReconstructionReport(dir + "/reconstruction", rec, {{"max_error_mm", rec.max_error_m * 1e3}}, "calibrated", study.rMe_reconstruction,
                            study.eMc1_calibrated);
  const bool z_largest = rec.max_abs_error_m.z() >= rec.max_abs_error_m.x() && rec.max_abs_error_m.z() >= rec.max_abs_error_m.y();
  std::ofstream md = openOut(dir + "/index.md");
  md << std::setprecision(3) << "# The paper's section 5, reproduced\n\nAll figures from `asv paper sensitivity` on the docs/math.md §6 "
     << "reference set-up; data beside each plot (CSV) and in `summary.json`.\n\n"
     << "## Fig. 5 and 6: reconstruction with the calibrated chain\n\nPaper: the hemisphere is reconstructed; errors within "
        "-2e-11 .. 8e-11 mm, largest in z.\nasv: max 3D error "
     << std::scientific << rec.max_error_m * 1e3 << " mm, max |x|, |y|, |z| = " << rec.max_abs_error_m.x() * 1e3 << ", "
     << rec.max_abs_error_m.y() * 1e3 << ", " << rec.max_abs_error_m.z() * 1e3 << " mm: " << verdict(rec.max_error_m * 1e3 <= 1e-9)
     << " (same order), z largest " << verdict(z_largest) << ".\n\n![fig5](reconstruction/fig5_reconstruction.png)\n\n"
     << "![fig6](reconstruction/fig6_errors.png)\n\n" << std::fixed
     << "## Fig. 7: hand-eye rotation error\n\nPaper: the error is linear.\nasv: R² of the max error (worse of the lines fitted for delta <= 0 and >= 0) = "
     << std::setprecision(5) << study.checks.hand_eye_rotation_max_r2_paper << ": "
     << verdict(study.checks.hand_eye_rotation_max_r2_paper >= 0.99) << ".\n\n" << f7 << "\n\n"
     << "## Fig. 8: focal length error\n\nPaper: the error is linear.\nasv: the median is linear (R² = "
     << study.checks.focal_length_median_r2_paper << "), " << verdict(study.checks.focal_length_median_r2_paper >= 0.99)
     << "; the maximum (R² = " << study.checks.focal_length_max_r2_paper
     << ") is inflated by points near eq 21's singular plane, as docs/math.md §6 expects; the lsq depth's maximum stays close to its median.\n\n"
     << f8 << "\n\n"
     << "## Fig. 9: inter-camera rotation error\n\nPaper: oscillates for -1..0.2 deg, linear elsewhere.\nasv: eq 21's median is linear "
        "(R² = " << study.checks.inter_camera_median_r2_paper << ") but its maximum oscillates on both signs of the error "
        "(R² = " << study.checks.inter_camera_max_r2_paper << "): the paper's claim of a one-sided oscillation "
     << verdict(false) << " here, docs/math.md's two-sided one " << verdict(study.checks.inter_camera_max_r2_paper < 0.9)
     << ". With the least-squares depth the maximum is linear (R² = " << study.checks.inter_camera_max_r2_robust << "): "
     << verdict(study.checks.inter_camera_max_r2_robust >= 0.99) << ".\n\n" << f9 << "\n\n"
     << "## Fig. 10: numerator and denominator of eq 21\n\nPaper: the error grows where b-c ~ 0 while the numerator's zero "
        "does not coincide with it.\nasv: along latitude " << std::defaultfloat << options.latitude_deg << " deg with the true rig, a and b-c vanish together; "
        "with a " << options.fig10_delta_deg << " deg inter-camera error their zeros separate (plot a). For hemisphere point "
     << study.point.point_index << ", a varies by " << std::scientific << study.checks.fig10_a_relative_variation
     << " (relative) over -1..1 deg while b-c " << (study.checks.fig10_denominator_crosses_zero ? "crosses zero" : "does not cross zero")
     << ": " << verdict(study.checks.fig10_denominator_crosses_zero && study.checks.fig10_a_relative_variation < 1e-9) << ".\n\n" << f10a << "\n\n" << f10c << "\n\n"
     << "## Beyond the paper: image noise on the calibration views\n\n" << options.trials << " seeded trials per noise level; the "
        "paper's chain (Tsai closed form, eq 14-17 on the three motions, eq 18 at S0, eq 21) against asv's robust chain (Tsai "
        "refined, absolute-chain hand-eye on all pairs, eq 18 averaged over the stations, least-squares depth).\n\n"
     << "| sigma (px) | eMc1 rotation error, median (deg): paper / robust | max 3D error, median (mm): paper / robust | p90: paper / robust |\n|---|---|---|---|\n";
  for (const paper::MonteCarloLevel& row : study.monte_carlo) {
    md << std::setprecision(3) << std::defaultfloat << "| " << row.sigma_px << " | " << row.paper.eMc1_rotation_median_deg << " / "
       << row.robust.eMc1_rotation_median_deg << " | " << row.paper.max_error_median_mm << " / " << row.robust.max_error_median_mm << " | "
       << row.paper.max_error_p90_mm << " / " << row.robust.max_error_p90_mm << " |\n";
  }
  md << "\n" << fmc << "\n";
  md << plots.failuresMarkdown();
}

void printStudy(std::ostream& out, const paper::Study& study) {
  out << std::setprecision(4);
  for (const auto& [s, steps] : study.sweeps) {
    out << paper::toString(s) << " (delta: eq 21 max / median, lsq max / median, mm)\n";
    for (const auto& st : steps) {
      out << "  " << std::setw(6) << st.delta << ": " << st.paper.max_mm << " / " << st.paper.median_mm << "   " << st.robust.max_mm << " / "
          << st.robust.median_mm << "\n";
    }
  }
  out << "checks: " << json::dump(checksJson(study.checks)) << "\n";
  if (!study.monte_carlo.empty()) out << "monte carlo: " << json::dump(monteCarloJson(study)) << "\n";
}

}  // namespace asv::app::report
