// SPDX-License-Identifier: GPL-2.0-or-later
#include "messaging/launcher.h"

#include <cmath>
#include "geometry/units.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>

#include "geometry/error.h"
#include "messaging/lcm_url.h"
#include "messaging/node.h"
#include "messaging/udpm_guard.h"
#include "sim/rig_calibration.h"
#include "stereo/rig_io.h"

namespace asv::msg {

ProcessGroup::~ProcessGroup() { terminate(); }

void ProcessGroup::spawn(const std::string& name, const std::vector<std::string>& args) {
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  argv.reserve(copy.size() + 1);
  for (std::string& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw Error("launch: fork failed for " + name + ": " + std::strerror(errno));
  if (pid == 0) {
    close_range(3, ~0U, 0);  // the launcher's LCM sockets and files are not the node's
    execv(argv[0], argv.data());
    _exit(127);
  }
  children_.push_back({name, pid});
}

std::string ProcessGroup::pollExited() {
  for (Child& c : children_) {
    int st = 0;
    if (c.pid > 0 && waitpid(c.pid, &st, WNOHANG) == c.pid) {
      c.pid = -1;
      return c.name + " exited (" + (WIFEXITED(st) ? "code " + std::to_string(WEXITSTATUS(st)) : "signal " + std::to_string(WTERMSIG(st))) +
             ")";
    }
  }
  return "";
}

void ProcessGroup::terminate(double grace_s) {
  for (const Child& c : children_) {
    if (c.pid > 0) kill(c.pid, SIGTERM);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_s);
  for (Child& c : children_) {
    while (c.pid > 0) {
      int st = 0;
      if (waitpid(c.pid, &st, WNOHANG) == c.pid) {
        c.pid = -1;
      } else if (std::chrono::steady_clock::now() > deadline) {
        kill(c.pid, SIGKILL);
        waitpid(c.pid, &st, 0);
        c.pid = -1;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
  }
}

int launchPriority(const std::string& kind) {
  if (kind == "robot") return 80;
  if (kind == "controller") return 70;
  if (kind == "estimator") return 60;
  return 50;
}

namespace {

/// The command line of `asv node KIND` for a launch (rig_file: the scenario's calibration, run once).
std::vector<std::string> nodeArgs(const LaunchOptions& o, const std::string& kind, const std::string& rig_file) {
  std::vector<std::string> args = {o.executable, "node", kind, "--config", o.config, "--rate", std::to_string(o.robot_rate_hz)};
  if (!o.lcm_url.empty()) args.insert(args.end(), {"--lcm-url", o.lcm_url});
  for (const std::string& kv : o.channel_overrides) args.insert(args.end(), {"--channel", kv});
  if (o.clock_offset_ms != 0) args.insert(args.end(), {"--clock-offset-ms", std::to_string(o.clock_offset_ms)});
  if (o.realtime) args.insert(args.end(), {"--rt-priority", std::to_string(launchPriority(kind))});
  const FootageNodeRequest& f = o.footage;
  const bool footage = !f.sources.source.empty() && (kind == "cameras" || kind == "estimator");
  if (!rig_file.empty() && !footage && (kind == "estimator" || kind == "controller")) args.insert(args.end(), {"--rig", rig_file});
  if (!footage) return args;
  args.insert(args.end(), {"--target", f.sources.target});
  if (kind == "cameras") {
    args.insert(args.end(), {"--source", f.sources.source, "--wait-for-arm", "--max-skew-ms", std::to_string(f.sources.max_skew_s * 1e3)});
    if (!f.sources.source2.empty()) args.insert(args.end(), {"--source2", f.sources.source2});
  } else {
    if (!f.camera.empty()) args.insert(args.end(), {"--camera", f.camera});
    if (!f.rig.empty()) args.insert(args.end(), {"--rig", f.rig});
  }
  return args;
}

/// Footage: the estimator and the controller subscribed before the first frame, which waits for
/// the robot's first joint state.
void footageOrder(std::vector<std::string>& kinds) {
  std::vector<std::string> order;
  for (const char* k : {"estimator", "controller", "robot", "cameras"}) {
    if (std::find(kinds.begin(), kinds.end(), k) != kinds.end()) order.emplace_back(k);
  }
  kinds = order;
}

}  // namespace

namespace {

/// The nodes to start: options.nodes (or all four), each known and named once.
std::vector<std::string> launchKinds(const LaunchOptions& o) {
  std::vector<std::string> kinds = o.nodes;
  if (kinds.empty()) kinds = {"robot", "cameras", "estimator", "controller"};
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    const std::string& k = kinds[i];
    if (k != "robot" && k != "cameras" && k != "estimator" && k != "controller") {
      throw InputError("launch: --nodes '" + k + "', expected robot, cameras, estimator or controller");
    }
    if (std::find(kinds.begin(), kinds.begin() + static_cast<std::ptrdiff_t>(i), k) != kinds.begin() + static_cast<std::ptrdiff_t>(i)) {
      throw InputError("launch: --nodes names '" + k + "' twice");
    }
  }
  return kinds;
}

/// The run as the truth channel and the controller's status tell it, both timed by their reception
/// here (this process's clock: the cameras and the controller may run on hosts of other clocks),
/// from the first truth pose.
struct LaunchWatch {
  struct Status {
    double t;
    int state;
    double translation_mm, rotation_deg;
  };
  LaunchResult* r;
  const Scenario* sc;
  std::int64_t world_start = INT64_MIN;
  std::vector<TimedError> truth;
  std::vector<Status> statuses;
  void status(const lcm::ReceiveBuffer* rb, const std::string&) {
    asv::servo_status_t m;
    std::string why;
    if (!safeDecode(rb->data, rb->data_size, m, why)) return;
    ++r->status_messages;
    if (m.converged == 1) r->converged = true;
    if (world_start != INT64_MIN && m.state >= 0 && m.state <= static_cast<int>(ServoState::Predicting)) {
      statuses.push_back({static_cast<double>(rb->recv_utime - world_start) * 1e-6, m.state, m.translation_error_m * 1e3, m.rotation_error_rad * kDegPerRad});
    }
  }
  void truthPose(const lcm::ReceiveBuffer* rb, const std::string&) {
    asv::pose_t m;
    std::string why;
    if (!safeDecode(rb->data, rb->data_size, m, why)) return;
    try {
      const PoseMessage p = fromMessage(m);
      if (!p.estimate.c1Mo) return;
      if (world_start == INT64_MIN) world_start = rb->recv_utime;
      ++r->truth_messages;
      // The servoed frame's TRUE pose: camera 1's (c1 -> o_true) or, active cameras, the hand's (e -> o_true).
      const PoseDistance e = distance(sc->servoGoal() * p.estimate.c1Mo->inverse(), Pose());
      truth.push_back({static_cast<double>(rb->recv_utime - world_start) * 1e-6, e.translation_m * 1e3, e.rotation_rad * kDegPerRad});
    } catch (const InputError&) {
    }
  }
  /// The final TRUE error and, for a moving target, the tracking figures over the scoring window.
  void score(LaunchResult& out) const {
    if (!truth.empty()) {
      out.final_true_translation_mm = truth.back().translation_mm;
      out.final_true_rotation_deg = truth.back().rotation_deg;
    }
    if (!out.moving) return;
    TrackingFigures& f = out.tracking;
    // tracked: the TRUE error (the world node's truth) inside the tolerance over the window.
    scoreTrueError(*sc, truth, truth.empty() ? 0.0 : truth.back().t_s, f);
    for (const Status& s : statuses) {
      if (s.t >= f.from_s) f.lost_steps += s.state == static_cast<int>(ServoState::TargetLost);
    }
    if (out.exit_code == 0 && !f.tracked && out.outcome.rfind("ran ", 0) == 0) out.exit_code = 3;
  }
};

/// A temporary file removed with this object ("" : none).
struct TempFile {
  std::string name;
  ~TempFile() {
    if (!name.empty()) std::remove(name.c_str());
  }
};

/// The scenario's calibration run once, here, for the estimator and the controller (--rig): two
/// nodes calibrating side by side took seconds of both cores while the cameras' world clock ran.
void writeCalibratedRig(const Scenario& sc, TempFile& file) {
  Scenario calibrated = sc;
  runScenarioCalibration(calibrated);
  char name[] = "/tmp/asv_launch_rig_XXXXXX";
  const int fd = mkstemp(name);
  if (fd < 0) throw Error(std::string("launch: cannot create a temporary rig file: ") + std::strerror(errno));
  close(fd);
  file.name = name;
  saveRig(file.name, makeRigFile(calibrated.camera1, calibrated.camera2, calibrated.eMc1, calibrated.eMc2));
}

void checkFootage(const LaunchOptions& o, const Scenario& sc) {
  if (sc.moving()) throw InputError("launch --source: " + o.config + " has a moving target; footage runs with a still target's scenario");
  if (o.footage.sources.target.empty()) throw InputError("launch --source: --target is required");
  if (o.footage.camera.empty() == o.footage.rig.empty()) throw InputError("launch --source: give --camera for one camera or --rig for two (not both)");
}

}  // namespace

LaunchResult launchNodes(const LaunchOptions& o, const std::atomic<bool>& stop) {
  const LcmUrl url = parseLcmUrl(o.lcm_url);  // an empty URL is $LCM_DEFAULT_URL
  if (url.scheme == "memq") {
    throw InputError("LCM URL " + url.url + " is in-process only" + (o.lcm_url.empty() ? " (it is $LCM_DEFAULT_URL)" : "") +
                     "; separate processes need udpm://239.255.76.67:7667?ttl=0 (in a namespace)");
  }
  const Scenario sc = loadScenario(o.config);  // fail here, not in four children
  std::vector<std::string> kinds = launchKinds(o);
  const auto has = [&](const char* k) { return std::find(kinds.begin(), kinds.end(), k) != kinds.end(); };
  const bool footage = !o.footage.sources.source.empty();
  if (footage) checkFootage(o, sc);
  if (footage) footageOrder(kinds);
  if (!(std::abs(o.clock_offset_ms) <= 3.6e6)) throw InputError("launch: --clock-offset-ms must be within +-3600000");
  if (!(o.duration_s >= 0) || !std::isfinite(o.duration_s)) throw InputError("launch: --duration must be >= 0 s");
  const double duration_s = o.duration_s > 0 ? o.duration_s : sc.moving() ? sc.duration_s : 0.0;
  const Channels ch = Channels::withOverrides(o.channel_overrides);
  auto lcm = openLcm(o.lcm_url);
  LaunchResult r;
  r.moving = sc.moving();
  LaunchWatch watch{&r, &sc, INT64_MIN, {}, {}};
  lcm->subscribe(ch.servo_status, &LaunchWatch::status, &watch);
  lcm->subscribe(ch.truth, &LaunchWatch::truthPose, &watch);
  guardUdpmReceive(o.lcm_url);
  TempFile rig;
  if (sc.calibration_to_run && ((has("estimator") && !footage) || has("controller"))) writeCalibratedRig(sc, rig);
  ProcessGroup nodes;
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  for (const std::string& kind : kinds) nodes.spawn("node " + kind, nodeArgs(o, kind, rig.name));
  r.outcome = "stopped by a signal";
  while (!stop.load()) {
    lcm->handleTimeout(50);
    if (o.until_converged && r.converged) {
      r.outcome = "converged";
      break;
    }
    if (duration_s > 0 && !watch.truth.empty() && watch.truth.back().t_s >= duration_s) {
      r.outcome = "ran " + std::to_string(duration_s) + " s";
      break;
    }
    if (o.timeout_s > 0 && elapsed() > o.timeout_s) {
      r.outcome = "timeout after " + std::to_string(o.timeout_s) + " s";
      r.exit_code = 1;
      break;
    }
    const std::string died = nodes.pollExited();
    if (footage && died == "node cameras exited (code 0)") {
      // The last frame's pose and command on their way: half a second before the others stop.
      r.outcome = "the footage ended";
      for (int i = 0; i < 10; ++i) lcm->handleTimeout(50);
      break;
    }
    if (!died.empty()) {
      r.outcome = died;
      r.exit_code = 1;
      break;
    }
  }
  r.elapsed_s = elapsed();
  nodes.terminate();
  watch.score(r);
  return r;
}

}  // namespace asv::msg
