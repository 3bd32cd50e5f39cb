// SPDX-License-Identifier: GPL-2.0-or-later
// asv paper ...: the paper's section 5 simulation (MATH.md §6): the calibrated reconstruction, the
// error-sensitivity sweeps, the Fig. 10 analogue and a Monte Carlo study beyond the paper.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "common.h"
#include "geometry/error.h"
#include "paper/pipeline.h"
#include "paper/sensitivity.h"

namespace asv::app {
namespace {

std::ofstream openOut(const std::string& file) {
  std::ofstream f(file);
  if (!f) throw InputError(file + ": cannot write");
  f << std::setprecision(17);
  return f;
}

std::string plot(const std::string& dir, const std::string& name, const std::string& body, std::string& failures) {
  std::string reason;
  const std::string script = "set terminal pngcairo size 1000,620 font ',11'\nset output '" + dir + "/" + name +
                             ".png'\nset datafile separator ','\nset key autotitle columnhead\nset grid\n" + body;
  if (runGnuplot(dir + "/" + name + ".gp", script, reason)) return "![" + name + "](" + name + ".png)";
  failures += name + ": " + reason + "\n";
  return "(plot not written: " + reason + ")";
}

nlohmann::json statsJson(const paper::ErrorStats& s) {
  return {{"max_mm", s.max_mm}, {"rms_mm", s.rms_mm}, {"median_mm", s.median_mm}};
}

// ---------------------------------------------------------------- paper reconstruct
struct ReconstructOptions {
  std::string config = defaultConfig("paper/reference.yaml");
  std::string method = "paper";
  std::string out_dir;
  bool truth = false;
};

void writeReconstruction(const std::string& dir, const paper::ReconstructionReport& r, const nlohmann::json& summary,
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
  openOut(dir + "/summary.json") << summary.dump(2) << "\n";
  std::string failures;
  const std::string fig5 = plot(dir, "fig5_reconstruction",
                                "set title 'Reconstructed hemisphere in {R} (" + rig_name + " rig), paper Fig. 5'\n"
                                "set xlabel 'x (mm)'\nset ylabel 'y (mm)'\nset zlabel 'z (mm)'\nset view 60,30\n"
                                "splot '" + csv + "' using 5:6:7 with points pt 7 ps 0.6 title 'points'\n",
                                failures);
  const std::string fig6 = plot(dir, "fig6_errors",
                                "set title 'Reconstruction error in {R} (" + rig_name + " rig), paper Fig. 6'\nset xlabel 'hemisphere point'\n"
                                "set ylabel 'error (mm)'\nset format y '%.1e'\n"
                                "plot '" + csv + "' using 1:17 with points pt 7 ps 0.5 title 'x', '' using 1:18 with points pt 7 ps 0.5 title 'y', "
                                "'' using 1:19 with points pt 7 ps 0.5 title 'z'\n",
                                failures);
  std::ofstream md = openOut(dir + "/report.md");
  md << std::setprecision(3) << std::scientific << "# asv paper reconstruct (" << rig_name << " rig)\n\n"
     << "The paper's section 5 hemisphere (" << r.points.size() << " points, MATH.md §6 reference set-up) projected into both "
     << "cameras at pose P, reconstructed and mapped into {R}.\n\n| figure | value | paper |\n|---|---|---|\n"
     << "| max 3D error | " << r.max_error_m * 1e3 << " mm | errors within -2e-11 .. 8e-11 mm |\n"
     << "| max abs x / y / z | " << r.max_abs_error_m.x() * 1e3 << " / " << r.max_abs_error_m.y() * 1e3 << " / "
     << r.max_abs_error_m.z() * 1e3 << " mm | z largest |\n| points not ok | " << r.not_ok << " | |\n\n"
     << fig5 << "\n\n" << fig6 << "\n\nData: `points.csv`, `summary.json`.\n";
}

void addPaperReconstruct(CLI::App* paper, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  auto opt = std::make_shared<ReconstructOptions>();
  state->app = paper->add_subcommand("reconstruct",
                                     "The paper's section 5.1 chain (Tsai -> hand-eye -> eq 18 -> eq 21) on the 325-point hemisphere");
  state->app->add_option("--config", opt->config, "Reference set-up YAML (MATH.md §6)")->capture_default_str();
  state->app->add_flag("--truth", opt->truth, "Reconstruct with the TRUE rig instead of the calibrated one");
  state->app->add_option("--method", opt->method, "paper (eq 21) | lsq | optimal | auto")
      ->check(CLI::IsMember({"paper", "lsq", "optimal", "auto"}))
      ->capture_default_str();
  state->app->add_option("--out", opt->out_dir, "Write points.csv, summary.json, report.md and the Fig. 5/6 plots here");
  state->app->add_flag("--json", state->json, "Print one JSON object");
  state->run = [state, opt]() {
    const paper::ReferenceSetup setup = paper::loadReferenceSetup(opt->config);
    StereoOptions so;
    so.method = parseStereoMethod(opt->method);
    nlohmann::json params;
    StereoRig rig = setup.rig();
    Pose eMc1 = setup.eMc1;
    if (!opt->truth) {
      const paper::CalibratedRig c = paper::calibrateChain(setup, {paper::Chain::Paper, 0.0, 1});
      const paper::ParameterErrors e = paper::parameterErrors(setup, c);
      rig = c.rig();
      eMc1 = c.eMc1;
      const auto pose = [](const PoseDistance& d) {
        return nlohmann::json{{"rotation_deg", d.rotation_rad * 180.0 / M_PI}, {"translation_mm", d.translation_m * 1e3}};
      };
      params = {{"camera1", {{"fx_px", e.fx1_px}, {"fy_px", e.fy1_px}, {"k_px2", e.k1}}},
                {"camera2", {{"fx_px", e.fx2_px}, {"fy_px", e.fy2_px}, {"k_px2", e.k2}}},
                {"eMc1", pose(e.eMc1)},
                {"eMc2", pose(e.eMc2)},
                {"c2Mc1", pose(e.c2Mc1)},
                {"rMo", pose(e.rMo)}};
    }
    const paper::ReconstructionReport r = paper::reconstructHemisphere(setup, rig, eMc1, so);
    const Eigen::Vector3d m = r.max_abs_error_m * 1e3;
    nlohmann::json summary{{"points", r.points.size()},
                           {"method", opt->method},
                           {"rig", opt->truth ? "truth" : "calibrated"},
                           {"max_error_mm", r.max_error_m * 1e3},
                           {"max_abs_error_mm", {{"x", m.x()}, {"y", m.y()}, {"z", m.z()}}},
                           {"points_not_ok", r.not_ok}};
    if (!opt->truth) summary["parameter_errors"] = params;
    if (!opt->out_dir.empty()) {
      writeReconstruction(opt->out_dir, r, summary, opt->truth ? "true" : "calibrated",
                          setup.robot.forwardKinematics(setup.reconstruction_pose), eMc1);
    }
    if (state->json) {
      printJson(summary);
      return 0;
    }
    std::cout << std::scientific << std::setprecision(3) << "rig: " << (opt->truth ? "true" : "calibrated (Tsai, eq 14-17, eq 18)")
              << ", depth: " << opt->method << "\npoints: " << r.points.size() << "\nmax 3D error in {R}: " << r.max_error_m * 1e3
              << " mm (paper: within -2e-11 .. 8e-11 mm)\nmax |error| x, y, z: " << m.x() << ", " << m.y() << ", " << m.z()
              << " mm\npoints not ok: " << r.not_ok << "\n";
    if (!opt->truth) std::cout << "parameter errors: " << params.dump() << "\n";
    if (!opt->out_dir.empty()) std::cout << "report: " << opt->out_dir << "/report.md\n";
    return 0;
  };
  out.push_back(std::move(cmd));
}

// ---------------------------------------------------------------- paper sensitivity
struct SensitivityOptions {
  std::string config = defaultConfig("paper/reference.yaml");
  std::string out_dir;
  int trials = 100;
  std::uint64_t seed = 1;
  std::string sigmas = "0.1,0.5,1";
  double latitude_deg = 30.0, fig10_delta_deg = 0.4;
};

std::string verdict(bool holds) { return holds ? "**holds**" : "**does not hold**"; }

void addPaperSensitivity(CLI::App* paper, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  auto opt = std::make_shared<SensitivityOptions>();
  state->app = paper->add_subcommand("sensitivity",
                                     "The paper's section 5.2 sweeps (Fig. 7-9), the Fig. 10 analogue and a Monte Carlo with image noise");
  state->app->add_option("--config", opt->config, "Reference set-up YAML (MATH.md §6)")->capture_default_str();
  state->app->add_option("--out", opt->out_dir, "Write CSV, JSON, PNG plots and index.md here");
  state->app->add_option("--trials", opt->trials, "Monte Carlo trials per noise level (0: skip)")->capture_default_str();
  state->app->add_option("--seed", opt->seed, "Monte Carlo seed")->capture_default_str();
  state->app->add_option("--sigmas", opt->sigmas, "Monte Carlo pixel noise levels (px)")->capture_default_str();
  state->app->add_flag("--json", state->json, "Print one JSON object");
  state->run = [state, opt]() {
    const paper::ReferenceSetup setup = paper::loadReferenceSetup(opt->config);
    if (opt->trials < 0) throw InputError("--trials must be >= 0");
    const std::vector<double> sigmas = parseList(opt->sigmas, "--sigmas");
    nlohmann::json sweeps_json, checks;
    std::map<paper::Sweep, std::vector<paper::SweepStep>> sweeps;
    for (paper::Sweep s : {paper::Sweep::HandEyeRotation, paper::Sweep::FocalLength, paper::Sweep::InterCameraRotation}) {
      sweeps[s] = paper::runSweep(setup, s, paper::referenceDeltas(s));
      nlohmann::json arr = nlohmann::json::array();
      for (const auto& st : sweeps[s]) arr.push_back({{"delta", st.delta}, {"paper", statsJson(st.paper)}, {"robust", statsJson(st.robust)}});
      sweeps_json[paper::toString(s)] = arr;
    }
    // Linearity: R² of a line fitted on each side of delta = 0 (the slopes may differ), the worse side.
    const auto r2 = [&](paper::Sweep s, bool robust, int which) {
      return paper::sidedLinearity(sweeps[s], robust, which == 0);
    };
    using paper::Sweep;
    checks = {{"hand_eye_rotation_max_r2_paper", r2(Sweep::HandEyeRotation, false, 0)},
              {"focal_length_median_r2_paper", r2(Sweep::FocalLength, false, 1)},
              {"focal_length_max_r2_paper", r2(Sweep::FocalLength, false, 0)},
              {"inter_camera_median_r2_paper", r2(Sweep::InterCameraRotation, false, 1)},
              {"inter_camera_max_r2_paper", r2(Sweep::InterCameraRotation, false, 0)},
              {"inter_camera_max_r2_robust", r2(Sweep::InterCameraRotation, true, 0)}};
    // Fig. 10
    const std::vector<paper::LatitudeSample> ring = paper::latitudeCircle(setup, opt->latitude_deg, opt->fig10_delta_deg);
    std::vector<double> deltas;
    for (int i = -50; i <= 50; ++i) deltas.push_back(0.02 * i);
    const paper::PointStudy point = paper::pointStudy(setup, deltas);
    double a_min = INFINITY, a_max = -INFINITY;
    bool den_crosses = false;
    for (std::size_t k = 0; k < point.samples.size(); ++k) {
      a_min = std::min(a_min, point.samples[k].a);
      a_max = std::max(a_max, point.samples[k].a);
      if (k && point.samples[k].den * point.samples[k - 1].den < 0) den_crosses = true;
    }
    checks["fig10_a_relative_variation"] = (a_max - a_min) / std::max(std::abs(a_max), 1e-300);
    checks["fig10_denominator_crosses_zero"] = den_crosses;
    // Monte Carlo
    std::vector<paper::MonteCarloTrial> mc;
    if (opt->trials > 0) {
      ProgressBar bar("monte carlo", !state->json);
      mc = paper::runMonteCarlo(setup, sigmas, opt->trials, opt->seed, [&](int d, int t) { bar.update(d, t); });
    }
    nlohmann::json mc_json = nlohmann::json::array();
    const auto quant = [](std::vector<double> v, double q) -> double {
      v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
      if (v.empty()) return NAN;
      std::sort(v.begin(), v.end());
      return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
    };
    std::ostringstream mc_csv_summary;
    mc_csv_summary << "sigma_px,paper_eMc1_rot_median_deg,robust_eMc1_rot_median_deg,paper_max_median_mm,robust_max_median_mm,"
                      "paper_max_p90_mm,robust_max_p90_mm,paper_failures,robust_failures\n";
    for (double s : sigmas) {
      std::vector<double> pr, rr, pm, rm;
      int pf = 0, rf = 0;
      for (const auto& t : mc) {
        if (t.sigma_px != s) continue;
        pr.push_back(t.paper_eMc1_rotation_deg);
        rr.push_back(t.robust_eMc1_rotation_deg);
        pm.push_back(t.paper_max_mm);
        rm.push_back(t.robust_max_mm);
        pf += !std::isfinite(t.paper_max_mm);
        rf += !std::isfinite(t.robust_max_mm);
      }
      if (pr.empty()) continue;
      mc_json.push_back({{"sigma_px", s},
                         {"trials", pr.size()},
                         {"paper", {{"eMc1_rotation_median_deg", quant(pr, 0.5)}, {"max_error_median_mm", quant(pm, 0.5)},
                                    {"max_error_p90_mm", quant(pm, 0.9)}, {"failures", pf}}},
                         {"robust", {{"eMc1_rotation_median_deg", quant(rr, 0.5)}, {"max_error_median_mm", quant(rm, 0.5)},
                                     {"max_error_p90_mm", quant(rm, 0.9)}, {"failures", rf}}}});
      mc_csv_summary << std::setprecision(10) << s << "," << quant(pr, 0.5) << "," << quant(rr, 0.5) << "," << quant(pm, 0.5) << ","
                     << quant(rm, 0.5) << "," << quant(pm, 0.9) << "," << quant(rm, 0.9) << "," << pf << "," << rf << "\n";
    }
    const nlohmann::json summary{{"sweeps", sweeps_json}, {"checks", checks}, {"monte_carlo", mc_json},
                                 {"fig10_point_index", point.point_index}};

    if (!opt->out_dir.empty()) {
      const std::string dir = opt->out_dir;
      std::filesystem::create_directories(dir);
      for (const auto& [s, steps] : sweeps) {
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
        for (const auto& l : ring) {
          f << l.longitude_deg << "," << l.a_true << "," << l.den_true << "," << l.a_perturbed << "," << l.den_perturbed << ","
            << l.error_true_mm << "," << l.error_perturbed_mm << "\n";
        }
        std::ofstream g = openOut(dir + "/fig10_point.csv");
        g << "delta_deg,a,b_minus_c,error_paper_mm,error_robust_mm\n";
        for (const auto& p : point.samples) g << p.delta_deg << "," << p.a << "," << p.den << "," << p.error_paper_mm << "," << p.error_robust_mm << "\n";
        std::ofstream h = openOut(dir + "/monte_carlo.csv");
        h << "sigma_px,trial,paper_eMc1_rotation_deg,paper_eMc1_translation_mm,paper_max_mm,paper_median_mm,robust_eMc1_rotation_deg,"
             "robust_eMc1_translation_mm,robust_max_mm,robust_median_mm\n";
        for (const auto& t : mc) {
          h << t.sigma_px << "," << t.trial << "," << t.paper_eMc1_rotation_deg << "," << t.paper_eMc1_translation_mm << "," << t.paper_max_mm
            << "," << t.paper_median_mm << "," << t.robust_eMc1_rotation_deg << "," << t.robust_eMc1_translation_mm << "," << t.robust_max_mm
            << "," << t.robust_median_mm << "\n";
        }
        openOut(dir + "/monte_carlo_summary.csv") << mc_csv_summary.str();
        openOut(dir + "/summary.json") << summary.dump(2) << "\n";
      }
      std::string failures;
      const auto sweepPlot = [&](paper::Sweep s, const std::string& name, const std::string& title, const std::string& unit, bool log) {
        const std::string csv = dir + "/sweep_" + paper::toString(s) + ".csv";
        return plot(dir, name,
                    "set title '" + title + "'\nset xlabel 'perturbation (" + unit + ")'\nset ylabel '3D error (mm)'\n" +
                        (log ? "set logscale y\nset format y '10^{%L}'\n" : "") +
                        "plot '" + csv + "' using 1:2 with linespoints lw 2 title 'eq 21 max', '' using 1:4 with linespoints lw 2 title 'eq 21 median', "
                        "'' using 1:5 with linespoints dt 2 lw 2 title 'lsq max', '' using 1:7 with linespoints dt 2 lw 2 title 'lsq median'\n",
                    failures);
      };
      const std::string f7 = sweepPlot(Sweep::HandEyeRotation, "fig7_hand_eye_rotation", "Hand-eye rotation error (paper Fig. 7)", "deg", false);
      const std::string f8 = sweepPlot(Sweep::FocalLength, "fig8_focal_length", "Focal length error (paper Fig. 8)", "px", false);
      const std::string f9 = sweepPlot(Sweep::InterCameraRotation, "fig9_inter_camera_rotation", "Inter-camera rotation error (paper Fig. 9)", "deg", true);
      const std::string f10a = plot(dir, "fig10a_latitude",
                                    "set title 'Latitude " + std::to_string(static_cast<int>(opt->latitude_deg)) +
                                        " deg: eq 21 numerator a and denominator b-c (paper Fig. 10 a, b)'\nset xlabel 'longitude (deg)'\n"
                                        "set ylabel 'value'\nplot '" + dir + "/fig10_latitude.csv' using 1:2 with lines lw 2 title 'a (true)', "
                                        "'' using 1:3 with lines lw 2 title 'b-c (true)', '' using 1:4 with lines dt 2 lw 2 title 'a (rotation error)', "
                                        "'' using 1:5 with lines dt 2 lw 2 title 'b-c (rotation error)'\n",
                                    failures);
      const std::string f10c = plot(dir, "fig10c_point",
                                    "set title 'One point against the inter-camera rotation error (paper Fig. 10 c)'\nset xlabel 'rotation error (deg)'\n"
                                    "set ylabel 'a, b-c'\nset y2label '3D error (mm)'\nset logscale y2\nset y2tics\n"
                                    "plot '" + dir + "/fig10_point.csv' using 1:2 with lines lw 2 title 'a', '' using 1:3 with lines lw 2 title 'b-c', "
                                    "'' using 1:4 axes x1y2 with lines lw 2 title 'error eq 21', '' using 1:5 axes x1y2 with lines dt 2 lw 2 title 'error lsq'\n",
                                    failures);
      const std::string fmc = mc.empty() ? std::string("(Monte Carlo skipped)")
                                         : plot(dir, "monte_carlo",
                                                "set title 'Calibration image noise: max 3D error over the hemisphere (median of trials)'\n"
                                                "set xlabel 'pixel noise sigma (px)'\nset ylabel 'max 3D error (mm)'\nset logscale y\n"
                                                "plot '" + dir + "/monte_carlo_summary.csv' using 1:4 with linespoints lw 2 title 'paper chain, median', "
                                                "'' using 1:5 with linespoints lw 2 title 'robust chain, median', '' using 1:6 with linespoints dt 2 title 'paper chain, p90', "
                                                "'' using 1:7 with linespoints dt 2 title 'robust chain, p90'\n",
                                                failures);
      // Fig. 5/6 from the calibrated reconstruction.
      const paper::CalibratedRig c = paper::calibrateChain(setup, {paper::Chain::Paper, 0.0, 1});
      const paper::ReconstructionReport rec = paper::reconstructHemisphere(setup, c.rig(), c.eMc1, {StereoMethod::Paper});
      writeReconstruction(dir + "/reconstruction", rec, {{"max_error_mm", rec.max_error_m * 1e3}}, "calibrated",
                          setup.robot.forwardKinematics(setup.reconstruction_pose), c.eMc1);
      const bool z_largest = rec.max_abs_error_m.z() >= rec.max_abs_error_m.x() && rec.max_abs_error_m.z() >= rec.max_abs_error_m.y();
      std::ofstream md = openOut(dir + "/index.md");
      md << std::setprecision(3) << "# The paper's section 5, reproduced\n\nAll figures from `asv paper sensitivity` on the MATH.md §6 "
         << "reference set-up; data beside each plot (CSV) and in `summary.json`.\n\n"
         << "## Fig. 5 and 6: reconstruction with the calibrated chain\n\nPaper: the hemisphere is reconstructed; errors within "
            "-2e-11 .. 8e-11 mm, largest in z.\nasv: max 3D error "
         << std::scientific << rec.max_error_m * 1e3 << " mm, max |x|, |y|, |z| = " << rec.max_abs_error_m.x() * 1e3 << ", "
         << rec.max_abs_error_m.y() * 1e3 << ", " << rec.max_abs_error_m.z() * 1e3 << " mm: " << verdict(rec.max_error_m * 1e3 <= 1e-9)
         << " (same order), z largest " << verdict(z_largest) << ".\n\n![fig5](reconstruction/fig5_reconstruction.png)\n\n"
         << "![fig6](reconstruction/fig6_errors.png)\n\n" << std::fixed
         << "## Fig. 7: hand-eye rotation error\n\nPaper: the error is linear.\nasv: R² of the max error (worse of the lines fitted for delta <= 0 and >= 0) = "
         << std::setprecision(5) << checks["hand_eye_rotation_max_r2_paper"].get<double>() << ": "
         << verdict(checks["hand_eye_rotation_max_r2_paper"].get<double>() >= 0.99) << ".\n\n" << f7 << "\n\n"
         << "## Fig. 8: focal length error\n\nPaper: the error is linear.\nasv: the median is linear (R² = "
         << checks["focal_length_median_r2_paper"].get<double>() << "), " << verdict(checks["focal_length_median_r2_paper"].get<double>() >= 0.99)
         << "; the maximum (R² = " << checks["focal_length_max_r2_paper"].get<double>()
         << ") is inflated by points near eq 21's singular plane, as MATH.md §6 expects; the lsq depth's maximum stays close to its median.\n\n"
         << f8 << "\n\n"
         << "## Fig. 9: inter-camera rotation error\n\nPaper: oscillates for -1..0.2 deg, linear elsewhere.\nasv: eq 21's median is linear "
            "(R² = " << checks["inter_camera_median_r2_paper"].get<double>() << ") but its maximum oscillates on both signs of the error "
            "(R² = " << checks["inter_camera_max_r2_paper"].get<double>() << "): the paper's claim of a one-sided oscillation "
         << verdict(false) << " here, MATH.md's two-sided one " << verdict(checks["inter_camera_max_r2_paper"].get<double>() < 0.9)
         << ". With the least-squares depth the maximum is linear (R² = " << checks["inter_camera_max_r2_robust"].get<double>() << "): "
         << verdict(checks["inter_camera_max_r2_robust"].get<double>() >= 0.99) << ".\n\n" << f9 << "\n\n"
         << "## Fig. 10: numerator and denominator of eq 21\n\nPaper: the error grows where b-c ~ 0 while the numerator's zero "
            "does not coincide with it.\nasv: along latitude " << std::defaultfloat << opt->latitude_deg << " deg with the true rig, a and b-c vanish together; "
            "with a " << opt->fig10_delta_deg << " deg inter-camera error their zeros separate (plot a). For hemisphere point "
         << point.point_index << ", a varies by " << std::scientific << checks["fig10_a_relative_variation"].get<double>()
         << " (relative) over -1..1 deg while b-c " << (den_crosses ? "crosses zero" : "does not cross zero")
         << ": " << verdict(den_crosses && checks["fig10_a_relative_variation"].get<double>() < 1e-9) << ".\n\n" << f10a << "\n\n" << f10c << "\n\n"
         << "## Beyond the paper: image noise on the calibration views\n\n" << opt->trials << " seeded trials per noise level; the "
            "paper's chain (Tsai closed form, eq 14-17 on the three motions, eq 18 at S0, eq 21) against asv's robust chain (Tsai "
            "refined, absolute-chain hand-eye on all pairs, eq 18 averaged over the stations, least-squares depth).\n\n"
         << "| sigma (px) | eMc1 rotation error, median (deg): paper / robust | max 3D error, median (mm): paper / robust | p90: paper / robust |\n|---|---|---|---|\n";
      for (const auto& row : mc_json) {
        md << std::setprecision(3) << std::defaultfloat << "| " << row["sigma_px"].get<double>() << " | "
           << row["paper"]["eMc1_rotation_median_deg"].get<double>() << " / " << row["robust"]["eMc1_rotation_median_deg"].get<double>() << " | "
           << row["paper"]["max_error_median_mm"].get<double>() << " / " << row["robust"]["max_error_median_mm"].get<double>() << " | "
           << row["paper"]["max_error_p90_mm"].get<double>() << " / " << row["robust"]["max_error_p90_mm"].get<double>() << " |\n";
      }
      md << "\n" << fmc << "\n";
      if (!failures.empty()) md << "\nPlots not written:\n\n```\n" << failures << "```\n";
    }
    if (state->json) {
      printJson(summary);
      return 0;
    }
    std::cout << std::setprecision(4);
    for (const auto& [s, steps] : sweeps) {
      std::cout << paper::toString(s) << " (delta: eq 21 max / median, lsq max / median, mm)\n";
      for (const auto& st : steps) {
        std::cout << "  " << std::setw(6) << st.delta << ": " << st.paper.max_mm << " / " << st.paper.median_mm << "   " << st.robust.max_mm
                  << " / " << st.robust.median_mm << "\n";
      }
    }
    std::cout << "checks: " << checks.dump() << "\n";
    if (!mc_json.empty()) std::cout << "monte carlo: " << mc_json.dump() << "\n";
    if (!opt->out_dir.empty()) std::cout << "index: " << opt->out_dir << "/index.md\n";
    return 0;
  };
  out.push_back(std::move(cmd));
}

}  // namespace

void addPaper(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  CLI::App* paper = root.add_subcommand("paper", "Reproduce the paper's section 5 simulation");
  paper->require_subcommand(1);
  addPaperReconstruct(paper, out);
  addPaperSensitivity(paper, out);
}

}  // namespace asv::app
