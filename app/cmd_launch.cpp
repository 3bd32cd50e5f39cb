// SPDX-License-Identifier: GPL-2.0-or-later
// asv launch: the four nodes of the servo loop as separate processes (lib/messaging/launcher.h).
#include <cmath>
#include <iostream>

#include "common.h"
#include "messaging/launcher.h"
#include "report/sim_report.h"

namespace asv::app {

namespace {

struct LaunchCliOptions : LcmOptions {
  bool until_converged = false;
  double timeout_s = 0;
  double rate_hz = 1000.0;
  bool realtime = false;
  double duration_s = 0;
  std::vector<std::string> nodes;
  double clock_offset_ms = 0;
  msg::FootageNodeRequest footage;
  double max_skew_ms = 10.0;
};

void addLaunchOptions(CLI::App* app, LaunchCliOptions& o) {
  addLcmOptions(app, o);
  app->add_flag("--until-converged", o.until_converged, "Exit 0 once the controller reports convergence");
  app->add_option("--timeout", o.timeout_s, "Give up after this many seconds (exit 1); 0: no limit");
  app->add_option("--rate", o.rate_hz, "robot node: joint_state rate (Hz)")->capture_default_str();
  app->add_flag("--realtime", o.realtime,
                       "Run the nodes SCHED_FIFO (--rt-priority robot 80, controller 70, estimator 60, cameras 50); needs root or CAP_SYS_NICE");
  app->add_option("--duration", o.duration_s, "Run this many seconds from the first frame, then stop (a moving target: its tracking "
                                                      "figures; exit 3 if not tracked); default: a moving scenario's duration_s")
      ->check(CLI::Range(0.0, 1e5));
  app->add_option("--nodes", o.nodes, "Start only these nodes (comma-separated: robot,cameras,estimator,controller), this host's "
                                              "share of a loop split over machines (docs/messages.md, Across machines); default all four")
      ->delimiter(',');
  app->add_option("--clock-offset-ms", o.clock_offset_ms, "Tests: passed to every node (asv node --clock-offset-ms)")
      ->check(CLI::Range(-3.6e6, 3.6e6));
  app->add_option("--source", o.footage.sources.source, "Run the cameras and the estimator on real frames (asv track's sources) "
                                                                 "instead of the simulated scene, until they end; needs --target and --camera or --rig");
  app->add_option("--source2", o.footage.sources.source2, "The second camera's frames (with --rig)");
  app->add_option("--camera", o.footage.camera, "With --source: the camera file of one camera");
  app->add_option("--rig", o.footage.rig, "With --source2: the rig file of the two cameras");
  app->add_option("--target", o.footage.sources.target, "With --source: apriltag:36h11:SIZE_M[:ID] | aprilgrid:COLSxROWS:TAG_M:SPACING");
  app->add_option("--max-skew-ms", o.max_skew_ms, "Two sources: frames further apart in time are not paired")->check(CLI::Range(0.0, 1000.0));
}

}  // namespace

void addLaunch(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  auto opt = std::make_shared<LaunchCliOptions>();
  state->app = root.add_subcommand("launch", "Start the four nodes as separate processes; stop them on SIGINT/SIGTERM");
  addLaunchOptions(state->app, *opt);
  state->app->add_flag("--json", state->json, "Print the outcome as JSON");
  state->run = [state, opt]() {
    msg::LaunchOptions o;
    o.config = opt->config;
    o.lcm_url = opt->lcm_url;
    o.channel_overrides = opt->channels;
    o.robot_rate_hz = opt->rate_hz;
    o.realtime = opt->realtime;
    o.until_converged = opt->until_converged;
    o.timeout_s = opt->timeout_s;
    o.duration_s = opt->duration_s;
    o.nodes = opt->nodes;
    o.clock_offset_ms = opt->clock_offset_ms;
    o.footage = opt->footage;
    o.footage.sources.max_skew_s = opt->max_skew_ms * 1e-3;
    const msg::LaunchResult r = msg::launchNodes(o, installStopSignals());
    if (state->json) {
      nlohmann::json j = {{"outcome", r.outcome}, {"converged", r.converged}, {"elapsed_s", r.elapsed_s}, {"status_messages", r.status_messages}};
      if (r.moving) {
        j["tracking"] = report::trackingJson(r.tracking);
        j["truth_messages"] = r.truth_messages;
      }
      if (std::isfinite(r.final_true_translation_mm)) {
        j["final_true_error"] = {{"translation_mm", r.final_true_translation_mm}, {"rotation_deg", r.final_true_rotation_deg}};
      }
      printJson(j);
    } else {
      std::cout << "asv launch: " << r.outcome << " (" << r.elapsed_s << " s, converged: " << (r.converged ? "yes" : "no") << ")\n";
      if (std::isfinite(r.final_true_translation_mm)) {
        std::cout << "final TRUE error of the servoed frame: " << r.final_true_translation_mm << " mm / " << r.final_true_rotation_deg << " deg\n";
      }
      if (r.moving) {
        std::cout << "tracking from " << r.tracking.from_s << " s: TRUE error RMS " << r.tracking.rms_translation_mm << " mm / "
                  << r.tracking.rms_rotation_deg << " deg, max " << r.tracking.max_translation_mm << " mm; lost " << r.tracking.lost_steps
                  << (r.tracking.tracked ? "; tracked\n" : "; NOT tracked\n");
      }
    }
    return r.exit_code;
  };
  out.push_back(std::move(cmd));
}

}  // namespace asv::app
