// SPDX-License-Identifier: GPL-2.0-or-later
// asv paper ...: the paper's section 5 simulation (docs/math.md §6): the calibrated reconstruction, the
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
#include "paper/study.h"
#include "report/paper_report.h"
#include "geometry/units.h"

namespace asv::app {
namespace {

// ---------------------------------------------------------------- paper reconstruct
struct ReconstructOptions {
  std::string config = defaultConfig("paper/reference.yaml");
  std::string method = "paper";
  std::string out_dir;
  bool truth = false;
};

nlohmann::json parameterErrorsJson(const paper::ParameterErrors& e) {
  const auto pose = json::poseError;
  return {{"camera1", {{"fx_px", e.fx1_px}, {"fy_px", e.fy1_px}, {"k_px2", e.k1}}},
          {"camera2", {{"fx_px", e.fx2_px}, {"fy_px", e.fy2_px}, {"k_px2", e.k2}}},
          {"eMc1", pose(e.eMc1)},
          {"eMc2", pose(e.eMc2)},
          {"c2Mc1", pose(e.c2Mc1)},
          {"rMo", pose(e.rMo)}};
}

void addPaperReconstruct(CLI::App* paper, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  auto opt = std::make_shared<ReconstructOptions>();
  state->app = paper->add_subcommand("reconstruct",
                                     "The paper's section 5.1 chain (Tsai -> hand-eye -> eq 18 -> eq 21) on the 325-point hemisphere");
  state->app->add_option("--config", opt->config, "Reference set-up YAML (docs/math.md §6)")->capture_default_str();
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
      params = parameterErrorsJson(e);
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
      report::writeReconstructionReport(opt->out_dir, r, summary, opt->truth ? "true" : "calibrated",
                          setup.robot.forwardKinematics(setup.reconstruction_pose), eMc1);
    }
    if (state->json) {
      printJson(summary);
      return 0;
    }
    std::cout << std::scientific << std::setprecision(3) << "rig: " << (opt->truth ? "true" : "calibrated (Tsai, eq 14-17, eq 18)")
              << ", depth: " << opt->method << "\npoints: " << r.points.size() << "\nmax 3D error in {R}: " << r.max_error_m * 1e3
              << " mm (paper: within -2e-11 .. 8e-11 mm)\nmax |error| x, y, z: " << m.x() << ", " << m.y() << ", " << m.z()
              << " mm\npoints by status: " << report::statusCounts(r) << " (near_singular: near eq 21's singular plane, solved by "
              << "least squares)\n";
    if (!opt->truth) std::cout << "parameter errors: " << json::dump(params) << "\n";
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

void addPaperSensitivity(CLI::App* paper, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  auto opt = std::make_shared<SensitivityOptions>();
  state->app = paper->add_subcommand("sensitivity",
                                     "The paper's section 5.2 sweeps (Fig. 7-9), the Fig. 10 analogue and a Monte Carlo with image noise");
  state->app->add_option("--config", opt->config, "Reference set-up YAML (docs/math.md §6)")->capture_default_str();
  state->app->add_option("--out", opt->out_dir, "Write CSV, JSON, PNG plots and index.md here");
  state->app->add_option("--trials", opt->trials, "Monte Carlo trials per noise level (0: skip)")->capture_default_str();
  state->app->add_option("--seed", opt->seed, "Monte Carlo seed")->capture_default_str();
  state->app->add_option("--sigmas", opt->sigmas, "Monte Carlo pixel noise levels (px)")->capture_default_str();
  state->app->add_flag("--json", state->json, "Print one JSON object");
  state->run = [state, opt]() {
    const paper::ReferenceSetup setup = paper::loadReferenceSetup(opt->config);
    paper::StudyOptions o;
    o.trials = opt->trials;
    o.seed = opt->seed;
    o.sigmas_px = parseList(opt->sigmas, "--sigmas");
    o.latitude_deg = opt->latitude_deg;
    o.fig10_delta_deg = opt->fig10_delta_deg;
    ProgressBar bar("monte carlo", !state->json);
    o.progress = [&](int done, int total) { bar.update(done, total); };
    const paper::Study study = paper::runStudy(setup, o);
    if (!opt->out_dir.empty()) report::writeStudyReport(opt->out_dir, study, o);
    if (state->json) {
      printJson(report::studyJson(study));
      return 0;
    }
    report::printStudy(std::cout, study);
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
