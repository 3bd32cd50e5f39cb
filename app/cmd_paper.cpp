// SPDX-License-Identifier: GPL-2.0-or-later
// asv paper ...: the paper's section 5 simulation (MATH.md §6).
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>

#include "common.h"
#include "geometry/error.h"
#include "paper/reference_setup.h"

namespace asv::app {
namespace {

struct PaperReconstructOptions {
  std::string config = defaultConfig("paper/reference.yaml");
  std::string method = "paper";
  std::string out_dir;
  bool truth = false;
};

nlohmann::json reportJson(const paper::ReconstructionReport& r, const std::string& method) {
  const Eigen::Vector3d m = r.max_abs_error_m * 1e3;
  return {{"points", r.points.size()},
          {"method", method},
          {"rig", "truth"},
          {"max_error_mm", r.max_error_m * 1e3},
          {"max_abs_error_mm", {{"x", m.x()}, {"y", m.y()}, {"z", m.z()}}},
          {"points_not_ok", r.not_ok}};
}

void writeOutputs(const std::string& dir, const paper::ReconstructionReport& r, const nlohmann::json& summary) {
  std::filesystem::create_directories(dir);
  const std::string csv = dir + "/points.csv";
  {
    std::ofstream f(csv);
    if (!f) throw InputError(dir + ": cannot write points.csv");
    f << std::setprecision(17)
      << "index,xw_m,yw_m,zw_m,u1_px,v1_px,u2_px,v2_px,zc1_m,a,b_minus_c,conditioning,status,ex_mm,ey_mm,ez_mm\n";
    for (std::size_t i = 0; i < r.points.size(); ++i) {
      const auto& p = r.points[i];
      const Eigen::Vector3d e = p.error_r * 1e3;
      f << i << "," << p.P_w.x() << "," << p.P_w.y() << "," << p.P_w.z() << "," << p.uv1.x() << "," << p.uv1.y() << ","
        << p.uv2.x() << "," << p.uv2.y() << "," << p.stereo.P_c1.z() << "," << p.stereo.a << "," << p.stereo.b - p.stereo.c
        << "," << p.stereo.conditioning << "," << toString(p.stereo.status) << "," << e.x() << "," << e.y() << "," << e.z()
        << "\n";
    }
  }
  {
    std::ofstream f(dir + "/summary.json");
    f << std::setprecision(17) << summary.dump(2) << "\n";
  }
  const std::string script =
      "set terminal pngcairo size 1000,600\nset output '" + dir +
      "/fig6_errors.png'\nset datafile separator ','\nset key autotitle columnhead\n"
      "set title 'Reconstruction error in {R}, true rig (paper Fig. 6 analogue)'\nset xlabel 'hemisphere point'\n"
      "set ylabel 'error (mm)'\nset format y '%.1e'\nset grid\n"
      "plot '" + csv + "' using 1:14 with points pt 7 ps 0.5 title 'x', '' using 1:15 with points pt 7 ps 0.5 title 'y', "
      "'' using 1:16 with points pt 7 ps 0.5 title 'z'\n";
  std::string reason;
  const bool plotted = runGnuplot(dir + "/fig6_errors.gp", script, reason);
  std::ofstream md(dir + "/report.md");
  md << "# asv paper reconstruct --truth\n\n"
     << "The paper's section 5 hemisphere (" << r.points.size() << " points, MATH.md §6 reference set-up) projected into "
     << "both cameras at pose P and reconstructed with eq 21 and the TRUE rig, mapped into {R}.\n\n"
     << "| figure | value | paper |\n|---|---|---|\n"
     << std::setprecision(3) << std::scientific << "| max 3D error | " << r.max_error_m * 1e3 << " mm | within -2e-11 .. 8e-11 mm |\n"
     << "| max abs x / y / z | " << r.max_abs_error_m.x() * 1e3 << " / " << r.max_abs_error_m.y() * 1e3 << " / "
     << r.max_abs_error_m.z() * 1e3 << " mm | z largest |\n"
     << "| points not ok | " << r.not_ok << " | |\n\n"
     << (plotted ? "![errors](fig6_errors.png)\n" : "Plot not written: " + reason + "\n")
     << "\nData: `points.csv`, `summary.json`.\n";
}

}  // namespace

void addPaper(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  CLI::App* paper = root.add_subcommand("paper", "Reproduce the paper's section 5 simulation");
  paper->require_subcommand(1);
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  auto opt = std::make_shared<PaperReconstructOptions>();
  state->app = paper->add_subcommand("reconstruct", "Reconstruct the paper's 325-point hemisphere and report errors in {R}");
  state->app->add_option("--config", opt->config, "Reference set-up YAML (MATH.md §6)")->capture_default_str();
  state->app->add_flag("--truth", opt->truth, "Use the TRUE rig parameters (the calibrated chain comes with the paper issue)")
      ->required();
  state->app->add_option("--method", opt->method, "paper (eq 21) | lsq | optimal | auto")
      ->check(CLI::IsMember({"paper", "lsq", "optimal", "auto"}))
      ->capture_default_str();
  state->app->add_option("--out", opt->out_dir, "Write points.csv, summary.json, report.md and a plot here");
  state->app->add_flag("--json", state->json, "Print one JSON object");
  state->run = [state, opt]() {
    const paper::ReferenceSetup setup = paper::loadReferenceSetup(opt->config);
    StereoOptions so;
    so.method = parseStereoMethod(opt->method);
    const paper::ReconstructionReport r = paper::reconstructHemisphere(setup, setup.rig(), setup.eMc1, so);
    const nlohmann::json summary = reportJson(r, opt->method);
    if (!opt->out_dir.empty()) writeOutputs(opt->out_dir, r, summary);
    if (state->json) {
      printJson(summary);
    } else {
      std::cout << std::scientific << std::setprecision(3) << "points: " << r.points.size() << "\n"
                << "max 3D error in {R}: " << r.max_error_m * 1e3 << " mm (paper: within -2e-11 .. 8e-11 mm)\n"
                << "max |error| x, y, z: " << r.max_abs_error_m.x() * 1e3 << ", " << r.max_abs_error_m.y() * 1e3 << ", "
                << r.max_abs_error_m.z() * 1e3 << " mm\n"
                << "points not ok: " << r.not_ok << "\n";
      if (!opt->out_dir.empty()) std::cout << "report: " << opt->out_dir << "/report.md\n";
    }
    return 0;
  };
  out.push_back(std::move(cmd));
}

}  // namespace asv::app
