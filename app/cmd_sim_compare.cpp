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

/// `asv sim-compare`'s options.
struct SimCompareCli {
  std::string config = defaultConfig("scenario/conveyor.yaml");
  std::string out_dir = "out/sim-compare";
  ComparisonOptions compare;
};

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

/// compare.csv: every run, one row each.
void writeRunsCsv(const std::string& file, const ComparisonResult& result, bool joints) {
  std::ofstream csv = report::openOut(file);
  csv << "controller,cameras,gaze,seed,both_cameras_fraction,rms_translation_mm,max_translation_mm,rms_rotation_deg,max_rotation_deg,lost_steps,estimate_rms_depth_mm,"
         "static_converged,static_settling_s,static_final_translation_mm,static_final_rotation_deg\n";
  for (const ComparisonRun& r : result.runs) {
    const TrackingFigures& f = r.moving.tracking;
    csv << toString(r.controller) << "," << toString(r.cameras) << "," << (joints ? (r.gaze ? "on" : "held") : "none") << "," << r.seed << ","
        << r.both_cameras_fraction << "," << f.rms_translation_mm << "," << f.max_translation_mm << "," << f.rms_rotation_deg << ","
        << f.max_rotation_deg << "," << f.lost_steps << "," << f.estimate_rms_depth_mm << "," << r.static_converged << "," << r.static_settling_s
        << "," << r.static_final_translation_mm << "," << r.static_final_rotation_deg << "\n";
  }
}

/// compare.json's runs.
nlohmann::json runsJson(const ComparisonResult& result, bool joints) {
  nlohmann::json runs = nlohmann::json::array();
  for (const ComparisonRun& r : result.runs) {
    nlohmann::json j = {{"controller", toString(r.controller)},
                        {"cameras", toString(r.cameras)},
                        {"seed", r.seed},
                        {"both_cameras_fraction", num(r.both_cameras_fraction)},
                        {"static", {{"converged", r.static_converged},
                                    {"settling_s", num(r.static_settling_s)},
                                    {"final_translation_mm", num(r.static_final_translation_mm)},
                                    {"final_rotation_deg", num(r.static_final_rotation_deg)}}}};
    if (joints) j["gaze"] = r.gaze;
    if (r.moving.moving) j["tracking"] = report::trackingJson(r.moving.tracking);
    runs.push_back(j);
  }
  return runs;
}

/// One configuration as compare.json's summary entry.
nlohmann::json configurationJson(const ConfigurationSummary& c) {
  return {{"both_cameras_fraction", num(c.both_cameras_mean)},         {"worst_both_cameras_fraction", num(c.both_cameras_min)},
          {"rms_translation_mm", num(c.rms_translation_mm)},           {"worst_rms_translation_mm", num(c.worst_rms_translation_mm)},
          {"max_translation_mm", num(c.worst_max_translation_mm)},     {"rms_rotation_deg", num(c.rms_rotation_deg)},
          {"lost_steps", num(c.lost_steps)},                           {"tracked", c.tracked},
          {"runs", c.runs},                                            {"estimate_rms_depth_mm", num(c.estimate_rms_depth_mm)},
          {"static_converged", c.static_converged},                    {"static_settling_s", num(c.static_settling_s)},
          {"static_final_translation_mm", num(c.static_final_translation_mm)}, {"static_final_rotation_deg", num(c.static_final_rotation_deg)}};
}

/// One configuration's row of compare.md's table: means, worst in brackets.
void tableRow(std::ostream& md, const ConfigurationSummary& c) {
  md << "| " << c.label << " | " << 100 * c.both_cameras_mean << " (" << 100 * c.both_cameras_min << ") | " << c.rms_translation_mm << " ("
     << c.worst_rms_translation_mm << ") | " << c.max_translation_mm << " (" << c.worst_max_translation_mm << ") | " << c.rms_rotation_deg << " ("
     << c.worst_rms_rotation_deg << ") | " << c.lost_steps << " (" << c.worst_lost_steps << ") | " << c.tracked << "/" << c.runs << " | "
     << c.estimate_rms_depth_mm << " | " << c.static_converged << "/" << c.runs << " | " << c.static_settling_s << " (" << c.worst_static_settling_s
     << ") | " << c.static_final_translation_mm << " (" << c.worst_static_final_translation_mm << ") | " << c.static_final_rotation_deg << " ("
     << c.worst_static_final_rotation_deg << ") |\n";
}

/// compare.md: the table, the ratios, summary.csv and its two plots.
std::string compareMarkdown(const Scenario& sc, const SimCompareCli& opt, const ComparisonResult& result, const ComparisonSummary& sum) {
  const bool joints = sc.active != nullptr;
  std::ostringstream md;
  md << std::setprecision(3) << "# asv sim-compare: " << sc.name << "\n\nScenario `" << opt.config << "`, " << opt.compare.seeds
     << " seeded starts (every initial joint moved by up to +-" << opt.compare.start_spread_deg << " deg), image noise "
     << (sc.render.noise_sigma > 0 ? sc.render.noise_sigma : opt.compare.noise_sigma) << " gray level(s). Means over the seeds, worst in "
     << "brackets. Tracking figures: the TRUE error of camera 1 against the desired pose relative to the " << (sc.moving() ? "moving" : "still")
     << " target, from " << sc.target_motion.start_s + sc.tracking_settle_s << " s on; still target: the same start with the target not moving."
     << (joints ? " The cameras are on joints: each configuration runs with the gaze on (`gaze`) and with the joints held at their "
                  "initial angles (`held`, the same cameras as a fixed rig); the servoed frame is the hand in both."
                : "")
     << "\n\n"
     << "| configuration | both cameras % | tracking RMS mm | tracking max mm | tracking RMS deg | frames lost | tracked | pose depth RMS mm | still: converged | still: settling s | still: final mm | still: final deg |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::ofstream tab = report::openOut(opt.out_dir + "/summary.csv");
  tab << "configuration,index,rms_translation_mm,max_translation_mm,rms_rotation_deg,lost_steps,estimate_rms_depth_mm\n";
  int index = 0;
  for (const ConfigurationSummary& c : sum.configurations) {
    tableRow(md, c);
    tab << "\"" << c.label << "\"," << index++ << "," << c.rms_translation_mm << "," << c.max_translation_mm << "," << c.rms_rotation_deg << ","
        << c.lost_steps << "," << c.estimate_rms_depth_mm << "\n";
  }
  tab.close();
  md << "\nPBVS / tracking, stereo, tracking RMS: " << sum.pbvs_over_tracking_rms << "x.\n\n"
     << "Pose depth (along camera 1's optical axis) stereo / mono, tracking runs: measured " << sum.depth_ratio_measured
     << "; the Cramer-Rao bound of the tag's corners at the desired pose gives " << sum.depth_ratio_bound << " (" << result.crb_depth_stereo_mm_per_px
     << " vs " << result.crb_depth_mono_mm_per_px << " mm per px of corner noise).\n\n";
  report::Plotter plots(opt.out_dir);
  const std::string s = opt.out_dir + "/summary.csv";
  md << plots.plot("tracking_rms", "set title 'Tracking: RMS of the TRUE error (mean over seeds)'\nset style fill solid 0.6\nset boxwidth 0.6\n"
                                   "set ylabel 'mm'\nset logscale y\nset xtics rotate by -20\nset datafile separator ','\nset key off\n"
                                   "plot '" + s + "' every ::1 using 2:3:xtic(1) with boxes\n")
     << "\n\n"
     << plots.plot("estimate_depth", "set title 'Pose estimate: RMS error along camera 1 optical axis'\nset style fill solid 0.6\nset boxwidth 0.6\n"
                                     "set ylabel 'mm'\nset xtics rotate by -20\nset datafile separator ','\nset key off\n"
                                     "plot '" + s + "' every ::1 using 2:7:xtic(1) with boxes\n")
     << "\n\nData: `compare.csv` (every run), `summary.csv`, `compare.json`.\n" << plots.failuresMarkdown();
  return md.str();
}

}  // namespace

void addSimCompare(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  auto opt = std::make_shared<SimCompareCli>();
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
    const bool joints = sc.active != nullptr;
    writeRunsCsv(opt->out_dir + "/compare.csv", result, joints);
    const ComparisonSummary sum = summarizeComparison(result, joints);
    const std::string md = compareMarkdown(sc, *opt, result, sum);
    report::openOut(opt->out_dir + "/compare.md") << md;
    nlohmann::json summary = nlohmann::json::object();
    for (const ConfigurationSummary& c : sum.configurations) summary[c.label] = configurationJson(c);
    const nlohmann::json all = {{"scenario", sc.name},
                                {"seeds", opt->compare.seeds},
                                {"configurations", summary},
                                {"pbvs_over_tracking_rms", num(sum.pbvs_over_tracking_rms)},
                                {"depth_ratio_stereo_over_mono", num(sum.depth_ratio_measured)},
                                {"depth_ratio_cramer_rao", num(sum.depth_ratio_bound)},
                                {"crb_depth_mm_per_px", {{"mono", result.crb_depth_mono_mm_per_px}, {"stereo", result.crb_depth_stereo_mm_per_px}}},
                                {"runs", runsJson(result, joints)}};
    report::openOut(opt->out_dir + "/compare.json") << json::dump(all, 2) << "\n";
    if (state->json) printJson(all);
    else std::cout << md.substr(0, md.find("\n\n![")) << "\nreport: " << opt->out_dir << "/compare.md\n";
    return 0;
  };
  out.push_back(std::move(cmd));
}

}  // namespace asv::app
