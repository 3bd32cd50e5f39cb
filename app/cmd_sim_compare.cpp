// SPDX-License-Identifier: GPL-2.0-or-later
// asv sim-compare: {pbvs, tracking} x {stereo, mono} on one scenario from N seeded starts, a
// markdown table, CSV, JSON and plots (the paper's "future work" comparison of mono and stereo).
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>

#include "common.h"
#include "report/plot.h"
#include "report/sim_report.h"
#include "sim/comparison.h"
#include "sim/rig_calibration.h"

namespace asv::app {
namespace {

struct Aggregate {
  std::vector<double> rms_t, max_t, rms_r, max_r, depth, lost, final_t, final_r, settle, both;
  int static_converged = 0, tracked = 0, runs = 0;
};

double mean(const std::vector<double>& v) {
  double s = 0;
  int n = 0;
  for (double x : v) {
    if (std::isfinite(x)) {
      s += x;
      ++n;
    }
  }
  return n ? s / n : NAN;
}
double worst(const std::vector<double>& v) {
  double m = NAN;
  for (double x : v) {
    if (std::isfinite(x)) m = std::isnan(m) ? x : std::max(m, x);
  }
  return m;
}
double minimum(const std::vector<double>& v) {
  double m = NAN;
  for (double x : v) {
    if (std::isfinite(x)) m = std::isnan(m) ? x : std::min(m, x);
  }
  return m;
}
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

/// "tracking stereo"; with camera joints, "tracking stereo gaze" or "tracking stereo held".
std::string label(const ComparisonRun& r, bool joints) {
  return std::string(toString(r.controller)) + " " + toString(r.cameras) + (joints ? (r.gaze ? " gaze" : " held") : "");
}

}  // namespace

void addSimCompare(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  struct Options {
    std::string config = defaultConfig("scenario/conveyor.yaml");
    std::string out_dir = "out/sim-compare";
    ComparisonOptions compare;
  };
  auto opt = std::make_shared<Options>();
  state->app = root.add_subcommand("sim-compare", "One scenario with {pbvs, tracking} x {stereo, mono} (x {gaze, held} for cameras on joints) from N seeded starts (image noise on): "
                                                  "tracking error, final error on a still target, settling time, frames lost");
  state->app->add_option("--config", opt->config, "Scenario YAML")->capture_default_str();
  state->app->add_option("--out", opt->out_dir, "Report directory (compare.md, compare.csv, compare.json, plots)")->capture_default_str();
  state->app->add_option("--seeds", opt->compare.seeds, "Seeded starts per configuration")->capture_default_str()->check(CLI::Range(1, 1000));
  state->app->add_flag("--json", state->json, "Print compare.json on stdout");
  state->run = [state, opt]() {
    const Scenario sc = loadCalibratedScenario(opt->config);
    ComparisonResult result;
    {
      ProgressBar bar("sim-compare", !state->json);
      result = compareControllers(sc, opt->compare, [&](int d, int t) { bar.update(d, t); });
    }
    std::filesystem::create_directories(opt->out_dir);
    std::map<std::string, Aggregate> agg;
    std::vector<std::string> order;
    nlohmann::json runs = nlohmann::json::array();
    std::ofstream csv = report::openOut(opt->out_dir + "/compare.csv");
    csv << "controller,cameras,gaze,seed,both_cameras_fraction,rms_translation_mm,max_translation_mm,rms_rotation_deg,max_rotation_deg,lost_steps,estimate_rms_depth_mm,"
           "static_converged,static_settling_s,static_final_translation_mm,static_final_rotation_deg\n";
    const bool joints = sc.active != nullptr;
    const std::string main_rig = joints ? " gaze" : "";  // the ratios below: active cameras when there are joints
    for (const ComparisonRun& r : result.runs) {
      const std::string key = label(r, joints);
      if (!agg.count(key)) order.push_back(key);
      Aggregate& a = agg[key];
      const TrackingFigures& f = r.moving.tracking;
      ++a.runs;
      a.rms_t.push_back(f.rms_translation_mm);
      a.max_t.push_back(f.max_translation_mm);
      a.rms_r.push_back(f.rms_rotation_deg);
      a.max_r.push_back(f.max_rotation_deg);
      a.depth.push_back(f.estimate_rms_depth_mm);
      a.lost.push_back(f.lost_steps);
      a.final_t.push_back(r.static_final_translation_mm);
      a.final_r.push_back(r.static_final_rotation_deg);
      a.settle.push_back(r.static_settling_s);
      a.both.push_back(r.both_cameras_fraction);
      a.static_converged += r.static_converged;
      a.tracked += f.tracked;
      csv << toString(r.controller) << "," << toString(r.cameras) << "," << (joints ? (r.gaze ? "on" : "held") : "none") << "," << r.seed << ","
          << r.both_cameras_fraction << "," << f.rms_translation_mm << "," << f.max_translation_mm
          << "," << f.rms_rotation_deg << "," << f.max_rotation_deg << "," << f.lost_steps << "," << f.estimate_rms_depth_mm << ","
          << r.static_converged << "," << r.static_settling_s << "," << r.static_final_translation_mm << "," << r.static_final_rotation_deg << "\n";
      nlohmann::json j = {{"controller", toString(r.controller)},
                          {"cameras", toString(r.cameras)},
                          {"seed", r.seed},
                          {"both_cameras_fraction", num(r.both_cameras_fraction)},
                          {"static", {{"converged", r.static_converged},
                                      {"settling_s", num(r.static_settling_s)},
                                      {"final_translation_mm", num(r.static_final_translation_mm)},
                                      {"final_rotation_deg", num(r.static_final_rotation_deg)}}}};
      if (joints) j["gaze"] = r.gaze;
      if (r.moving.moving) j["tracking"] = report::trackingJson(f);
      runs.push_back(j);
    }
    csv.close();
    // The summary rows, and the depth ratios: measured (tracking runs) against the bound.
    const double ratio_measured = mean(agg["tracking stereo" + main_rig].depth) / mean(agg["tracking mono" + main_rig].depth);
    const double ratio_bound = result.crb_depth_stereo_mm_per_px / result.crb_depth_mono_mm_per_px;
    nlohmann::json summary = nlohmann::json::object();
    std::ofstream tab = report::openOut(opt->out_dir + "/summary.csv");
    tab << "configuration,index,rms_translation_mm,max_translation_mm,rms_rotation_deg,lost_steps,estimate_rms_depth_mm\n";
    std::ostringstream md;
    md << std::setprecision(3) << "# asv sim-compare: " << sc.name << "\n\nScenario `" << opt->config << "`, " << opt->compare.seeds
       << " seeded starts (every initial joint moved by up to +-" << opt->compare.start_spread_deg << " deg), image noise "
       << (sc.render.noise_sigma > 0 ? sc.render.noise_sigma : opt->compare.noise_sigma) << " gray level(s). Means over the seeds, worst in "
       << "brackets. Tracking figures: the TRUE error of camera 1 against the desired pose relative to the "
       << (sc.moving() ? "moving" : "still") << " target, from " << sc.target_motion.start_s + sc.tracking_settle_s << " s on; "
       << "still target: the same start with the target not moving."
       << (joints ? " The cameras are on joints: each configuration runs with the gaze on (`gaze`) and with the joints held at their "
                    "initial angles (`held`, the same cameras as a fixed rig); the servoed frame is the hand in both."
                  : "")
       << "\n\n"
       << "| configuration | both cameras % | tracking RMS mm | tracking max mm | tracking RMS deg | frames lost | tracked | pose depth RMS mm | still: converged | still: settling s | still: final mm | still: final deg |\n"
       << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    int index = 0;
    for (const std::string& key : order) {
      const Aggregate& a = agg[key];
      md << "| " << key << " | " << 100 * mean(a.both) << " (" << 100 * minimum(a.both) << ") | " << mean(a.rms_t) << " (" << worst(a.rms_t) << ") | " << mean(a.max_t) << " (" << worst(a.max_t) << ") | "
         << mean(a.rms_r) << " (" << worst(a.rms_r) << ") | " << mean(a.lost) << " (" << worst(a.lost) << ") | " << a.tracked << "/" << a.runs
         << " | " << mean(a.depth) << " | " << a.static_converged << "/" << a.runs << " | " << mean(a.settle) << " (" << worst(a.settle)
         << ") | " << mean(a.final_t) << " (" << worst(a.final_t) << ") | " << mean(a.final_r) << " (" << worst(a.final_r) << ") |\n";
      tab << "\"" << key << "\"," << index++ << "," << mean(a.rms_t) << "," << mean(a.max_t) << "," << mean(a.rms_r) << "," << mean(a.lost) << ","
          << mean(a.depth) << "\n";
      summary[key] = {{"both_cameras_fraction", num(mean(a.both))},   {"worst_both_cameras_fraction", num(minimum(a.both))},
                      {"rms_translation_mm", num(mean(a.rms_t))},     {"worst_rms_translation_mm", num(worst(a.rms_t))},
                      {"max_translation_mm", num(worst(a.max_t))},    {"rms_rotation_deg", num(mean(a.rms_r))},
                      {"lost_steps", num(mean(a.lost))},              {"tracked", a.tracked},
                      {"runs", a.runs},                               {"estimate_rms_depth_mm", num(mean(a.depth))},
                      {"static_converged", a.static_converged},       {"static_settling_s", num(mean(a.settle))},
                      {"static_final_translation_mm", num(mean(a.final_t))}, {"static_final_rotation_deg", num(mean(a.final_r))}};
    }
    tab.close();
    const double pbvs_over_tracking = mean(agg["pbvs stereo" + main_rig].rms_t) / mean(agg["tracking stereo" + main_rig].rms_t);
    md << "\nPBVS / tracking, stereo, tracking RMS: " << pbvs_over_tracking << "x.\n\n"
       << "Pose depth (along camera 1's optical axis) stereo / mono, tracking runs: measured " << ratio_measured
       << "; the Cramer-Rao bound of the tag's corners at the desired pose gives " << ratio_bound << " (" << result.crb_depth_stereo_mm_per_px
       << " vs " << result.crb_depth_mono_mm_per_px << " mm per px of corner noise).\n\n";
    report::Plotter plots(opt->out_dir);
    const std::string s = opt->out_dir + "/summary.csv";
    md << plots.plot("tracking_rms", "set title 'Tracking: RMS of the TRUE error (mean over seeds)'\nset style fill solid 0.6\nset boxwidth 0.6\n"
                                     "set ylabel 'mm'\nset logscale y\nset xtics rotate by -20\nset datafile separator ','\nset key off\n"
                                     "plot '" + s + "' every ::1 using 2:3:xtic(1) with boxes\n")
       << "\n\n"
       << plots.plot("estimate_depth", "set title 'Pose estimate: RMS error along camera 1 optical axis'\nset style fill solid 0.6\nset boxwidth 0.6\n"
                                       "set ylabel 'mm'\nset xtics rotate by -20\nset datafile separator ','\nset key off\n"
                                       "plot '" + s + "' every ::1 using 2:7:xtic(1) with boxes\n")
       << "\n\nData: `compare.csv` (every run), `summary.csv`, `compare.json`.\n" << plots.failuresMarkdown();
    report::openOut(opt->out_dir + "/compare.md") << md.str();
    const nlohmann::json all = {{"scenario", sc.name},
                                {"seeds", opt->compare.seeds},
                                {"configurations", summary},
                                {"pbvs_over_tracking_rms", num(pbvs_over_tracking)},
                                {"depth_ratio_stereo_over_mono", num(ratio_measured)},
                                {"depth_ratio_cramer_rao", num(ratio_bound)},
                                {"crb_depth_mm_per_px", {{"mono", result.crb_depth_mono_mm_per_px}, {"stereo", result.crb_depth_stereo_mm_per_px}}},
                                {"runs", runs}};
    report::openOut(opt->out_dir + "/compare.json") << json::dump(all, 2) << "\n";
    if (state->json) printJson(all);
    else std::cout << md.str().substr(0, md.str().find("\n\n![")) << "\nreport: " << opt->out_dir << "/compare.md\n";
    return 0;
  };
  out.push_back(std::move(cmd));
}

}  // namespace asv::app
