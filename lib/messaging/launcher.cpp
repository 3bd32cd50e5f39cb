// SPDX-License-Identifier: GPL-2.0-or-later
#include "messaging/launcher.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include "geometry/error.h"
#include "messaging/lcm_url.h"
#include "messaging/node.h"
#include "messaging/udpm_guard.h"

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

LaunchResult launchNodes(const LaunchOptions& o, const std::atomic<bool>& stop) {
  const LcmUrl url = parseLcmUrl(o.lcm_url);  // an empty URL is $LCM_DEFAULT_URL
  if (url.scheme == "memq") {
    throw InputError("LCM URL " + url.url + " is in-process only" + (o.lcm_url.empty() ? " (it is $LCM_DEFAULT_URL)" : "") +
                     "; separate processes need udpm://239.255.76.67:7667?ttl=0 (in a namespace)");
  }
  requireStaticTarget(loadScenario(o.config));  // fail here, not in four children
  const Channels ch = Channels::withOverrides(o.channel_overrides);
  auto lcm = openLcm(o.lcm_url);
  LaunchResult r;
  struct Sub {
    LaunchResult* r;
    void handle(const lcm::ReceiveBuffer* rb, const std::string&) {
      asv::servo_status_t m;
      std::string why;
      if (!safeDecode(rb->data, rb->data_size, m, why)) return;
      ++r->status_messages;
      if (m.converged == 1) r->converged = true;
    }
  } sub{&r};
  lcm->subscribe(ch.servo_status, &Sub::handle, &sub);
  guardUdpmReceive(o.lcm_url);

  ProcessGroup nodes;
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  for (const std::string kind : {"robot", "cameras", "estimator", "controller"}) {
    std::vector<std::string> args = {o.executable, "node", kind, "--config", o.config, "--rate", std::to_string(o.robot_rate_hz)};
    if (!o.lcm_url.empty()) args.insert(args.end(), {"--lcm-url", o.lcm_url});
    for (const std::string& kv : o.channel_overrides) args.insert(args.end(), {"--channel", kv});
    if (o.realtime) args.insert(args.end(), {"--rt-priority", std::to_string(launchPriority(kind))});
    nodes.spawn("node " + kind, args);
  }
  r.outcome = "stopped by a signal";
  while (!stop.load()) {
    lcm->handleTimeout(50);
    if (o.until_converged && r.converged) {
      r.outcome = "converged";
      break;
    }
    if (o.timeout_s > 0 && elapsed() > o.timeout_s) {
      r.outcome = "timeout after " + std::to_string(o.timeout_s) + " s";
      r.exit_code = 1;
      break;
    }
    const std::string died = nodes.pollExited();
    if (!died.empty()) {
      r.outcome = died;
      r.exit_code = 1;
      break;
    }
  }
  r.elapsed_s = elapsed();
  nodes.terminate();
  return r;
}

}  // namespace asv::msg
