// SPDX-License-Identifier: GPL-2.0-or-later
// The four servo-loop nodes as separate processes (asv launch): a process group that starts them,
// notices a death and stops them, and the launch itself, which watches the controller's status.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cmath>
#include <string>
#include <vector>

#include "messaging/footage_nodes.h"
#include "sim/simulation.h"

namespace asv::msg {

/// Child processes started with execv; the destructor stops those still running (as terminate()).
class ProcessGroup {
 public:
  ProcessGroup() = default;
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  /// Starts args[0] with `args`, remembered under `name`. Throws asv::Error if fork fails; a child
  /// whose exec fails exits with code 127.
  void spawn(const std::string& name, const std::vector<std::string>& args);
  /// Reaps exited children without waiting; returns "NAME exited (code N | signal N)" for the first
  /// one found, "" when all are still running.
  std::string pollExited();
  /// SIGTERM to every running child, SIGKILL to those still running after `grace_s`; waits for all.
  void terminate(double grace_s = 3.0);

 private:
  struct Child {
    std::string name;
    pid_t pid = -1;
  };
  std::vector<Child> children_;
};

struct LaunchOptions {
  std::string executable = "/proc/self/exe";  ///< the asv binary that runs `asv node KIND`
  std::string config;                          ///< scenario file for every node
  std::string lcm_url;                         ///< "" : $LCM_DEFAULT_URL (must not be memq://)
  std::vector<std::string> channel_overrides;  ///< KEY=NAME, passed on to every node
  double robot_rate_hz = 1000.0;
  bool realtime = false;                       ///< SCHED_FIFO at launchPriority(kind)
  bool until_converged = false;                ///< stop once the controller reports convergence
  double timeout_s = 0.0;                      ///< 0: no limit
  /// > 0: run this long from the first frame (the world's start), then stop and score the run from
  /// the truth channel (a moving target's tracking figures). 0: the scenario's duration_s for a
  /// moving target, else none.
  double duration_s = 0.0;
  /// The nodes to start here (a subset of robot, cameras, estimator, controller; empty: all four):
  /// one host's share of a loop split over machines, the others started on their hosts.
  std::vector<std::string> nodes;
  double clock_offset_ms = 0.0;  ///< passed to every node (asv node --clock-offset-ms): tests only
  /// footage.sources.source set: the cameras node reads these frames and the estimator estimates
  /// from them (footage_nodes.h); the robot and the controller are the scenario's (a still target).
  /// The run ends when the footage does.
  FootageNodeRequest footage;
};

struct LaunchResult {
  std::string outcome;  ///< "converged", "timeout after ...", "node ... exited (...)", "stopped by a signal"
  bool converged = false;
  double elapsed_s = 0.0;
  long status_messages = 0;  ///< servo_status_t received from the controller
  int exit_code = 0;         ///< 0: converged, tracked or stopped by `stop`; 1: timeout or a node died; 3: not tracked
  bool moving = false;
  /// A moving target: the TRUE tracking error over the scenario's window, from the truth channel
  /// (one sample a frame) and the controller's status (lost steps, estimated error); the pose
  /// estimate's and the velocity's figures are not measured over LCM (NaN).
  TrackingFigures tracking;
  long truth_messages = 0;
  /// The servoed frame's TRUE error (camera 1, or the hand with active cameras) in the last truth
  /// message received; NaN when none came.
  double final_true_translation_mm = NAN, final_true_rotation_deg = NAN;
};

/// The priority `realtime` gives each node: the robot's 1 kHz loop above everything, then the
/// pipeline from its end (controller, estimator) to its start (the cameras, which compute most).
int launchPriority(const std::string& kind);

/// Starts robot, cameras, estimator and controller (or options.nodes), watches servo_status (from
/// wherever the controller runs) until the outcome, then stops them. `stop` (set by a signal handler) ends it too. Throws asv::InputError for an
/// in-process URL or a scenario that does not load (checked before any child starts).
LaunchResult launchNodes(const LaunchOptions& options, const std::atomic<bool>& stop);

}  // namespace asv::msg
