// SPDX-License-Identifier: GPL-2.0-or-later
// asv node KIND: one component of the servo loop as an LCM process.
#include <climits>
#include <cmath>
#include <iostream>
#include <optional>

#include "common.h"
#include "messaging/footage_nodes.h"
#include "messaging/message_json.h"
#include "messaging/node.h"
#include "messaging/realtime.h"
#include "messaging/udpm_guard.h"
#include "sim/rig_calibration.h"
#include "stereo/rig_io.h"

namespace asv::app {

namespace {

struct NodeOptions : LcmOptions {
  std::string kind;
  double rate_hz = 1000.0;
  bool images = false;
  double duration_s = 0;
  int rt_priority = 0;
  std::string rig;
  double clock_offset_ms = 0;
  msg::FootageNodeRequest footage;
  double max_skew_ms = 10.0;
};

void addNodeOptions(CLI::App* app, NodeOptions& o) {
  addLcmOptions(app, o);
  app->add_option("--rate", o.rate_hz, "robot: joint_state rate (Hz)")->capture_default_str();
  app->add_flag("--images", o.images, "cameras: also publish the raw frames (image_t)");
  app->add_option("--duration", o.duration_s, "Stop after this many seconds (0: run until a signal)");
  app->add_option("--rt-priority", o.rt_priority,
                         "Run SCHED_FIFO at this priority (1..99) with memory locked; 0: normal scheduling. Needs root or CAP_SYS_NICE")
      ->capture_default_str();
  app->add_option("--rig", o.rig, "estimator, controller: the calibrated rig (a rig file with eMc1 and eMc2, as asv calibrate-sim "
                                          "--output-rig writes) instead of running the scenario's calibration");
  app->add_option("--clock-offset-ms", o.clock_offset_ms,
                         "Tests: run this node's clock (its stamps and reception times) this far ahead (< 0: behind) of the machine's, "
                         "as on a host whose clock differs")
      ->check(CLI::Range(-3.6e6, 3.6e6))
      ->capture_default_str();
  app->add_option("--source", o.footage.sources.source, "cameras: real frames instead of the simulated scene (asv track's sources: "
                                                                 "images:, video:, v4l2:, dc1394:), files replayed at their own rate");
  app->add_option("--source2", o.footage.sources.source2, "cameras: the second camera's frames, paired by capture time");
  app->add_option("--max-skew-ms", o.max_skew_ms, "cameras, two sources: frames further apart in time are not paired")
      ->check(CLI::Range(0.0, 1000.0));
  app->add_option("--target", o.footage.sources.target, "cameras, estimator on footage: apriltag:36h11:SIZE_M[:ID] | "
                                                                  "aprilgrid:COLSxROWS:TAG_M:SPACING");
  app->add_flag("--wait-for-arm", o.footage.sources.wait_for_arm, "cameras on footage: hold the first frame until the robot node's "
                                                                           "first joint_state (asv launch passes it)");
  app->add_option("--camera", o.footage.camera, "estimator on footage: the camera file of one camera (as asv track)");
}

/// The scenario of a simulated node: the arm and the cameras use the true rig only (no
/// calibration run for them); the estimator and the controller the rig file's or the calibration's.
Scenario nodeScenario(const NodeOptions& o) {
  Scenario sc = loadScenario(o.config);
  if (!o.rig.empty()) {
    const RigFile rig = loadRig(o.rig);
    if (!rig.eMc1 || !rig.eMc2) throw InputError(o.rig + ": a rig file with eMc1 and eMc2 (asv calibrate-sim --output-rig writes one)");
    sc.eMc1 = *rig.eMc1;
    sc.eMc2 = *rig.eMc2;
    sc.calibration_to_run.reset();
    sc.calibration_note = "from the rig file " + o.rig;
  } else if (o.kind == "estimator" || o.kind == "controller") {
    runScenarioCalibration(sc);
  }
  return sc;
}
}  // namespace

void addNode(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  auto opt = std::make_shared<NodeOptions>();
  state->app = root.add_subcommand("node", "Run one component of the servo loop as an LCM node (until SIGINT/SIGTERM)");
  state->app->add_option("kind", opt->kind, "robot | cameras | estimator | controller")->required();
  addNodeOptions(state->app, *opt);
  state->app->add_flag("--json", state->json, "At exit, print the node's message counters as JSON");
  state->run = [state, opt]() {
    const std::atomic<bool>& stop = installStopSignals();
    // On footage (--target) the cameras and the estimator need no scenario; --rig is then the
    // cameras' rig file.
    const bool footage = !opt->footage.sources.target.empty() || !opt->footage.sources.source.empty();
    opt->footage.sources.max_skew_s = opt->max_skew_ms * 1e-3;
    if (footage) opt->footage.rig = opt->rig;
    // On footage no scenario is read: the nodes need none.
    std::optional<Scenario> sc;
    if (!footage) sc.emplace(nodeScenario(*opt));
    const msg::Channels ch = msg::Channels::withOverrides(opt->channels);
    // Real-time: memory locked before the node is made (its subscriptions start queueing then,
    // so nothing slow may come between them and the loop), the node made and warmed up at normal
    // priority, then SCHED_FIFO.
    const std::string who = "asv node " + opt->kind;
    msg::setClockOffset(static_cast<std::int64_t>(std::llround(opt->clock_offset_ms * 1e3)));
    if (opt->rt_priority != 0) msg::lockMemory(opt->rt_priority, who);
    auto lcm = msg::openLcm(opt->lcm_url);
    std::unique_ptr<msg::Node> node = footage ? msg::makeFootageNode(opt->kind, *lcm, ch, opt->footage, opt->images)
                                              : msg::makeNode(opt->kind, *lcm, ch, *sc, opt->rate_hz, opt->images);
    msg::guardUdpmReceive(opt->lcm_url);  // LCM 1.3.1's fragment overflow (messaging/udpm_guard.h)
    if (opt->rt_priority != 0) msg::enterFifo(opt->rt_priority, who);
    // Scripts wait for this line: the node is subscribed from here on (the estimator and the
    // controller first run the scenario's calibration, which takes seconds).
    std::cerr << (std::string("asv node ") + node->name() + ": ready\n") << std::flush;
    const std::int64_t until = opt->duration_s > 0 ? msg::wallMicros() + static_cast<std::int64_t>(opt->duration_s * 1e6) : INT64_MAX;
    const bool ok = msg::spin(*lcm, {node.get()}, stop, until);
    const nlohmann::json j{{"node", node->name()}, {"counters", msg::countersJson(node->counters())}};
    if (state->json) printJson(j);
    else std::cerr << (std::string("asv node ") + node->name() + ": " + json::dump(j["counters"]) + "\n") << std::flush;
    // A file:// log that reached its end is a normal end, not a failure; so is footage's end.
    return ok || opt->lcm_url.rfind("file://", 0) == 0 ? 0 : 1;
  };
  out.push_back(std::move(cmd));
}

}  // namespace asv::app
