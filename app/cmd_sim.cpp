// SPDX-License-Identifier: GPL-2.0-or-later
// asv sim: the dual-camera PBVS servo simulation, with a report (plots, frames, summary.json).
#include <iomanip>
#include <iostream>
#include <sstream>

#include "common.h"
#include "messaging/mirror.h"
#include "messaging/node.h"
#include "report/sim_report.h"
#include "sim/rig_calibration.h"

namespace asv::app {

namespace {

/// The run's outcome in a line or two: tracked (a moving target) or converged, the errors, the report.
void printSimOutcome(const SimulationResult& r, const std::string& out_dir) {
  const StepLog& last = r.log.back();
  if (r.arm.aborted) std::cout << r.arm.abort_reason << " (" << r.arm.total() << " limit violations)\n";
  if (r.moving) {
    const TrackingFigures& f = r.tracking;
    std::cout << std::setprecision(4) << (f.tracked ? "tracked" : "NOT tracked") << " a target moving at " << f.target_speed_m_s
              << " m/s for " << r.sim_time_s << " s; TRUE error from " << f.from_s << " s: RMS " << f.rms_translation_mm << " mm / "
              << f.rms_rotation_deg << " deg, max " << f.max_translation_mm << " mm / " << f.max_rotation_deg << " deg; lost "
              << f.lost_steps << " frames\nreport: " << out_dir << "/report.md\n";
  } else {
    std::ostringstream estimated;
    estimated << std::setprecision(4);
    if (std::isfinite(last.estimated_translation_mm)) {
      estimated << last.estimated_translation_mm << " mm / " << last.estimated_rotation_deg << " deg";
    } else {
      estimated << "none (" << toString(last.state) << ": no camera sees the tag)";
    }
    std::cout << std::setprecision(4) << (r.converged ? "converged" : "NOT converged") << " after " << r.iterations << " steps ("
              << r.sim_time_s << " s); final estimated error " << estimated.str() << ", true " << last.true_translation_mm << " mm / "
              << last.true_rotation_deg << " deg\nreport: " << out_dir << "/report.md\n";
  }
}

}  // namespace

void addSim(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  struct Options {
    std::string config = defaultConfig("scenario/default.yaml");
    std::string out_dir = "out/sim";
    std::string lcm_url;
    bool lcm_images = false;
    std::vector<std::string> channels;
    std::string controller, cameras;
    double duration_s = 0;
    bool plain_scene = false;
  };
  auto opt = std::make_shared<Options>();
  state->app = root.add_subcommand("sim", "Dual-camera PBVS of the 6R arm on an AprilTag (renders, detects, stereo pose, vpServo)");
  state->app->add_option("--config", opt->config, "Scenario YAML")->capture_default_str();
  state->app->add_option("--out", opt->out_dir, "Report directory (report.md, summary.json, plots, frames)")->capture_default_str();
  state->app->add_option("--lcm-url", opt->lcm_url,
                          "Mirror every message of the run onto this LCM URL, on the nodes' channels (e.g. file://out/sim.lcmlog?mode=w)");
  state->app->add_flag("--lcm-images", opt->lcm_images, "With --lcm-url: also publish the raw frames (image_t)");
  state->app->add_option("--channel", opt->channels, "Override a channel name, KEY=NAME (see asv node --help)");
  state->app->add_option("--controller", opt->controller, "pbvs (ViSP's vpServo law on the latest pose) or tracking (filter, prediction, "
                                                        "feed-forward of the target's motion); default: the scenario's, else tracking")
      ->check(CLI::IsMember({"pbvs", "tracking"}));
  state->app->add_option("--cameras", opt->cameras, "stereo, or mono (camera 1 alone, vpPose); default: the scenario's, else stereo")
      ->check(CLI::IsMember({"stereo", "mono"}));
  state->app->add_option("--duration", opt->duration_s, "Simulated seconds to run (a moving target runs exactly this long); default: the scenario's")
      ->check(CLI::Range(1e-3, 1e5));
  state->app->add_flag("--plain-scene", opt->plain_scene,
                       "Render the tag alone on a uniform gray field, ignoring the scenario's render.scene (photographs, lighting, "
                       "distractors); noise and blur stay");
  state->app->add_flag("--json", state->json, "Print summary.json on stdout");
  state->run = [state, opt]() {
    Scenario sc = loadCalibratedScenario(opt->config, opt->duration_s);
    if (opt->plain_scene) sc.realistic = false;
    if (!opt->controller.empty()) sc.controller = opt->controller == "pbvs" ? ControllerKind::Pbvs : ControllerKind::Tracking;
    if (!opt->cameras.empty()) sc.cameras = opt->cameras == "mono" ? CameraMode::Mono : CameraMode::Stereo;
    const msg::Channels channels = msg::Channels::withOverrides(opt->channels);
    std::unique_ptr<lcm::LCM> lcm;
    std::unique_ptr<msg::LcmMirror> mirror;
    if (!opt->lcm_url.empty()) {
      lcm = msg::openLcm(opt->lcm_url);
      mirror = std::make_unique<msg::LcmMirror>(*lcm, channels, opt->lcm_images);
    }
    SimulationResult r;
    {
      ProgressBar bar("sim", !state->json);
      r = runSimulation(sc, [&](int d, int t) { bar.update(d, t); }, mirror.get());
    }
    report::writeSimReport(opt->out_dir, opt->config, sc, r);
    if (state->json) {
      printJson(report::simSummary(sc, r));
    } else {
      printSimOutcome(r, opt->out_dir);
    }
    return r.succeeded() ? 0 : 3;
  };
  out.push_back(std::move(cmd));
}

}  // namespace asv::app
