// SPDX-License-Identifier: GPL-2.0-or-later
// asv node | launch | echo: the servo loop as separate LCM processes, and a decoder for our messages.
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <dirent.h>
#include <iostream>
#include <thread>

#include "common.h"
#include "geometry/error.h"
#include "messaging/lcm_url.h"
#include "messaging/node.h"
#include "messaging/udpm_guard.h"

namespace asv::app {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void onSignal(int) { g_stop.store(true); }

void installSignalHandlers() {
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

std::unique_ptr<lcm::LCM> openLcm(const std::string& url) {
  auto lcm = std::make_unique<lcm::LCM>(msg::receiveUrl(url));
  if (!lcm->good()) throw InputError("--lcm-url '" + url + "': LCM cannot open it");
  return lcm;
}

/// Real-time in two steps. First the memory, locked while the node is still at normal priority
/// (mlockall faults every mapped page in, a fraction of a second of kernel work that must not run
/// at a real-time priority: it would starve ksoftirqd, which delivers loopback packets, and the
/// other nodes' packets would be dropped); throws when the system refuses, a node asked to run
/// real-time must not quietly run without it.
void lockMemory(int priority, const std::string& who) {
  if (priority < 1 || priority > 99) {
    throw InputError(who + ": --rt-priority " + std::to_string(priority) + ", expected 1..99 (0: normal scheduling)");
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    throw Error(who + ": --rt-priority: mlockall failed: " + std::strerror(errno) + " (needs CAP_IPC_LOCK or a memlock limit, see ulimit -l)");
  }
}

/// Then SCHED_FIFO at `priority` for every thread of the process - LCM's receive thread, started
/// by the first subscription, included: it delivers every message - and for the threads started
/// later (they inherit it); a 1 us timer slack.
void enterFifo(int priority, const std::string& who) {
  sched_param sp{};
  sp.sched_priority = priority;
  DIR* dir = opendir("/proc/self/task");
  if (!dir) throw Error(who + ": cannot list /proc/self/task: " + std::strerror(errno));
  int threads = 0;
  while (const dirent* e = readdir(dir)) {
    char* end = nullptr;
    const long tid = std::strtol(e->d_name, &end, 10);
    if (end == e->d_name || *end != '\0') continue;
    if (sched_setscheduler(static_cast<pid_t>(tid), SCHED_FIFO, &sp) != 0) {
      const int err = errno;
      closedir(dir);
      throw Error(who + ": --rt-priority " + std::to_string(priority) + ": sched_setscheduler(SCHED_FIFO) failed: " + std::strerror(err) +
                  " (needs root, CAP_SYS_NICE or an rtprio limit, see ulimit -r)");
    }
    ++threads;
  }
  closedir(dir);
  if (threads == 0) throw Error(who + ": /proc/self/task lists no thread");
  prctl(PR_SET_TIMERSLACK, 1000UL, 0UL, 0UL, 0UL);
}

/// The priorities `asv launch --realtime` gives: the robot's 1 kHz loop above everything, then the
/// pipeline from its end (controller, estimator) to its start (the cameras, which compute most).
int launchPriority(const std::string& kind) {
  if (kind == "robot") return 80;
  if (kind == "controller") return 70;
  if (kind == "estimator") return 60;
  return 50;
}

nlohmann::json countersJson(const msg::NodeCounters& c) {
  return {{"received", c.received}, {"decode_errors", c.decode_errors}, {"invalid", c.invalid},
          {"stale", c.stale},       {"published", c.published},         {"last_error", c.last_error}};
}

template <class A>
std::vector<double> arr(const A& a, int n) {
  return std::vector<double>(a, a + n);
}

// One of our messages as JSON, recognised by its type hash; {"error": ...} when it is malformed.
nlohmann::json messageJson(const void* data, long size) {
  std::string why;
  const std::int64_t hash = msg::typeHash(data, size);
  const auto fail = [&](const char* type) { return nlohmann::json{{"type", type}, {"error", why}, {"bytes", size}}; };
  if (hash == asv::joint_state_t::getHash()) {
    asv::joint_state_t m;
    if (!msg::safeDecode(data, size, m, why)) return fail("joint_state_t");
    return {{"type", "joint_state_t"}, {"utime", m.utime}, {"seq", m.seq}, {"position_rad", m.position}, {"velocity_rad_s", m.velocity},
            {"stopped", m.stopped}};
  }
  if (hash == asv::joint_command_t::getHash()) {
    asv::joint_command_t m;
    if (!msg::safeDecode(data, size, m, why)) return fail("joint_command_t");
    return {{"type", "joint_command_t"}, {"utime", m.utime}, {"seq", m.seq}, {"pose_utime", m.pose_utime}, {"velocity_rad_s", m.velocity}};
  }
  if (hash == asv::image_features_t::getHash()) {
    asv::image_features_t m;
    if (!msg::safeDecode(data, size, m, why)) return fail("image_features_t");
    nlohmann::json d = nlohmann::json::array();
    for (const auto& t : m.detections) {
      d.push_back({{"id", t.id}, {"corner_u", arr(t.corner_u, 4)}, {"corner_v", arr(t.corner_v, 4)}, {"center", {t.center_u, t.center_v}}});
    }
    return {{"type", "image_features_t"}, {"utime", m.utime}, {"seq", m.seq}, {"camera", m.camera},
            {"width", m.width}, {"height", m.height}, {"detections", d}};
  }
  if (hash == asv::pose_t::getHash()) {
    asv::pose_t m;
    if (!msg::safeDecode(data, size, m, why)) return fail("pose_t");
    return {{"type", "pose_t"},           {"utime", m.utime}, {"seq", m.seq},
            {"parent_frame", m.parent_frame}, {"child_frame", m.child_frame}, {"translation_m", arr(m.position, 3)},
            {"quaternion_wxyz", arr(m.orientation, 4)}, {"valid", m.valid}, {"num_cameras", m.num_cameras}};
  }
  if (hash == asv::servo_status_t::getHash()) {
    asv::servo_status_t m;
    if (!msg::safeDecode(data, size, m, why)) return fail("servo_status_t");
    const char* state = m.state >= 0 && m.state <= 4 ? toString(static_cast<ServoState>(m.state)) : "?";
    return {{"type", "servo_status_t"}, {"utime", m.utime}, {"seq", m.seq}, {"pose_utime", m.pose_utime}, {"state", state},
            {"converged", m.converged}, {"translation_error_m", m.translation_error_m}, {"rotation_error_rad", m.rotation_error_rad},
            {"camera_velocity", arr(m.camera_velocity, 6)}, {"iterations", m.iterations}, {"stale_poses", m.stale_poses},
            {"decode_errors", m.decode_errors}};
  }
  if (hash == asv::image_t::getHash()) {
    asv::image_t m;
    if (!msg::safeDecode(data, size, m, why)) return fail("image_t");
    return {{"type", "image_t"}, {"utime", m.utime}, {"seq", m.seq}, {"camera", m.camera}, {"width", m.width}, {"height", m.height},
            {"bytes", m.size}};
  }
  return {{"type", "unknown"}, {"bytes", size}};
}

struct Common {
  std::string lcm_url;
  std::string config = defaultConfig("scenario/default.yaml");
  std::vector<std::string> channels;
  msg::Channels parsedChannels() const {
    msg::Channels c;
    for (const std::string& kv : channels) c.set(kv);
    return c;
  }
};

void addCommon(CLI::App* app, Common& c) {
  app->add_option("--lcm-url", c.lcm_url, "LCM URL (default: $LCM_DEFAULT_URL); udpm gets ttl=0 and a 4 MiB receive buffer");
  app->add_option("--config", c.config, "Scenario YAML (robot, cameras, rig, tag, desired pose)")->capture_default_str();
  app->add_option("--channel", c.channels,
                  "Override a channel, KEY=NAME; keys: joint_state joint_command features1 features2 image1 image2 target_pose servo_status");
}

}  // namespace

void addLcm(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  // ---- asv node --------------------------------------------------------------------------------
  {
    auto cmd = std::make_unique<Subcommand>();
    auto* state = cmd.get();
    struct Options : Common {
      std::string kind;
      double rate_hz = 1000.0;
      bool images = false;
      double duration_s = 0;
      int rt_priority = 0;
    };
    auto opt = std::make_shared<Options>();
    state->app = root.add_subcommand("node", "Run one component of the servo loop as an LCM node (until SIGINT/SIGTERM)");
    state->app->add_option("kind", opt->kind, "robot | cameras | estimator | controller")->required();
    addCommon(state->app, *opt);
    state->app->add_option("--rate", opt->rate_hz, "robot: joint_state rate (Hz)")->capture_default_str();
    state->app->add_flag("--images", opt->images, "cameras: also publish the raw frames (image_t)");
    state->app->add_option("--duration", opt->duration_s, "Stop after this many seconds (0: run until a signal)");
    state->app->add_option("--rt-priority", opt->rt_priority,
                           "Run SCHED_FIFO at this priority (1..99) with memory locked; 0: normal scheduling. Needs root or CAP_SYS_NICE")
        ->capture_default_str();
    state->app->add_flag("--json", state->json, "At exit, print the node's message counters as JSON");
    state->run = [state, opt]() {
      installSignalHandlers();
      // The arm and the cameras use the true rig only: no calibration run for them.
      const Scenario sc = loadScenario(opt->config, opt->kind == "estimator" || opt->kind == "controller");
      const msg::Channels ch = opt->parsedChannels();
      // Real-time: memory locked before the node is made (its subscriptions start queueing then,
      // so nothing slow may come between them and the loop), the node made and warmed up at normal
      // priority, then SCHED_FIFO.
      const std::string who = "asv node " + opt->kind;
      if (opt->rt_priority != 0) lockMemory(opt->rt_priority, who);
      auto lcm = openLcm(opt->lcm_url);
      std::unique_ptr<msg::Node> node = msg::makeNode(opt->kind, *lcm, ch, sc, opt->rate_hz, opt->images);
      msg::guardUdpmReceive(opt->lcm_url);  // LCM 1.3.1's fragment overflow (messaging/udpm_guard.h)
      if (opt->rt_priority != 0) enterFifo(opt->rt_priority, who);
      // Scripts wait for this line: the node is subscribed from here on (the estimator and the
      // controller first run the scenario's calibration, which takes seconds).
      std::cerr << (std::string("asv node ") + node->name() + ": ready\n") << std::flush;
      const std::int64_t until = opt->duration_s > 0 ? msg::wallMicros() + static_cast<std::int64_t>(opt->duration_s * 1e6) : INT64_MAX;
      const bool ok = msg::spin(*lcm, {node.get()}, g_stop, until);
      const nlohmann::json j{{"node", node->name()}, {"counters", countersJson(node->counters())}};
      if (state->json) printJson(j);
      else std::cerr << (std::string("asv node ") + node->name() + ": " + j["counters"].dump() + "\n") << std::flush;
      // A file:// log that reached its end is a normal end, not a failure.
      return ok || opt->lcm_url.rfind("file://", 0) == 0 ? 0 : 1;
    };
    out.push_back(std::move(cmd));
  }
  // ---- asv launch ------------------------------------------------------------------------------
  {
    auto cmd = std::make_unique<Subcommand>();
    auto* state = cmd.get();
    struct Options : Common {
      bool until_converged = false;
      double timeout_s = 0;
      double rate_hz = 1000.0;
      bool realtime = false;
    };
    auto opt = std::make_shared<Options>();
    state->app = root.add_subcommand("launch", "Start the four nodes as separate processes; stop them on SIGINT/SIGTERM");
    addCommon(state->app, *opt);
    state->app->add_flag("--until-converged", opt->until_converged, "Exit 0 once the controller reports convergence");
    state->app->add_option("--timeout", opt->timeout_s, "Give up after this many seconds (exit 1); 0: no limit");
    state->app->add_option("--rate", opt->rate_hz, "robot node: joint_state rate (Hz)")->capture_default_str();
    state->app->add_flag("--realtime", opt->realtime,
                         "Run the nodes SCHED_FIFO (--rt-priority robot 80, controller 70, estimator 60, cameras 50); needs root or CAP_SYS_NICE");
    state->app->add_flag("--json", state->json, "Print the outcome as JSON");
    state->run = [state, opt]() {
      const msg::LcmUrl url = msg::parseLcmUrl(opt->lcm_url);  // an empty --lcm-url is $LCM_DEFAULT_URL
      if (url.scheme == "memq") {
        throw InputError("LCM URL " + url.url + " is in-process only" + (opt->lcm_url.empty() ? " (it is $LCM_DEFAULT_URL)" : "") +
                         "; separate processes need udpm://239.255.76.67:7667?ttl=0 (in a namespace)");
      }
      installSignalHandlers();
      loadScenario(opt->config, false);  // fail here, not in four children
      const msg::Channels ch = opt->parsedChannels();
      auto lcm = openLcm(opt->lcm_url);
      bool converged = false;
      msg::NodeCounters counters;
      struct Sub {
        bool* converged;
        msg::NodeCounters* c;
        void handle(const lcm::ReceiveBuffer* rb, const std::string&) {
          asv::servo_status_t m;
          std::string why;
          if (!msg::safeDecode(rb->data, rb->data_size, m, why)) {
            ++c->decode_errors;
            return;
          }
          ++c->received;
          if (m.converged == 1) *converged = true;
        }
      } sub{&converged, &counters};
      lcm->subscribe(ch.servo_status, &Sub::handle, &sub);
      msg::guardUdpmReceive(opt->lcm_url);

      const std::vector<std::string> kinds = {"robot", "cameras", "estimator", "controller"};
      std::vector<pid_t> pids;
      const auto start = std::chrono::steady_clock::now();
      for (const std::string& kind : kinds) {
        std::vector<std::string> args = {"/proc/self/exe", "node", kind, "--config", opt->config, "--rate", std::to_string(opt->rate_hz)};
        if (!opt->lcm_url.empty()) args.insert(args.end(), {"--lcm-url", opt->lcm_url});
        for (const std::string& kv : opt->channels) args.insert(args.end(), {"--channel", kv});
        if (opt->realtime) args.insert(args.end(), {"--rt-priority", std::to_string(launchPriority(kind))});
        const pid_t pid = fork();
        if (pid < 0) throw Error(std::string("launch: fork failed: ") + std::strerror(errno));
        if (pid == 0) {
          std::vector<char*> argv;
          for (std::string& a : args) argv.push_back(a.data());
          argv.push_back(nullptr);
          execv(argv[0], argv.data());
          _exit(127);
        }
        pids.push_back(pid);
      }
      std::string outcome = "stopped by a signal";
      int code = 0;
      while (!g_stop.load()) {
        lcm->handleTimeout(50);
        if (opt->until_converged && converged) {
          outcome = "converged";
          break;
        }
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (opt->timeout_s > 0 && elapsed > opt->timeout_s) {
          outcome = "timeout after " + std::to_string(opt->timeout_s) + " s";
          code = 1;
          break;
        }
        bool died = false;
        for (std::size_t k = 0; k < pids.size(); ++k) {
          int st = 0;
          if (pids[k] > 0 && waitpid(pids[k], &st, WNOHANG) == pids[k]) {
            outcome = "node " + kinds[k] + " exited (" + (WIFEXITED(st) ? "code " + std::to_string(WEXITSTATUS(st)) : "signal " + std::to_string(WTERMSIG(st))) + ")";
            pids[k] = -1;
            died = true;
          }
        }
        if (died) {
          code = 1;
          break;
        }
      }
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      // Stop the nodes: SIGTERM, then SIGKILL after 3 s.
      for (pid_t p : pids) {
        if (p > 0) kill(p, SIGTERM);
      }
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
      for (pid_t& p : pids) {
        while (p > 0) {
          int st = 0;
          if (waitpid(p, &st, WNOHANG) == p) {
            p = -1;
          } else if (std::chrono::steady_clock::now() > deadline) {
            kill(p, SIGKILL);
            waitpid(p, &st, 0);
            p = -1;
          } else {
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
          }
        }
      }
      const nlohmann::json j{{"outcome", outcome}, {"converged", converged}, {"elapsed_s", elapsed}, {"status_messages", counters.received}};
      if (state->json) printJson(j);
      else std::cout << "asv launch: " << outcome << " (" << elapsed << " s, converged: " << (converged ? "yes" : "no") << ")\n";
      return code;
    };
    out.push_back(std::move(cmd));
  }
  // ---- asv echo --------------------------------------------------------------------------------
  {
    auto cmd = std::make_unique<Subcommand>();
    auto* state = cmd.get();
    struct Options {
      std::string channel, lcm_url;
      long count = 0;
      double timeout_s = 0;
    };
    auto opt = std::make_shared<Options>();
    state->app = root.add_subcommand("echo", "Decode and print asv messages on a channel (a regular expression), one JSON line each");
    state->app->add_option("channel", opt->channel, "Channel name or regular expression, e.g. 'ASV_.*'")->required();
    state->app->add_option("--lcm-url", opt->lcm_url, "LCM URL, e.g. file://run.lcmlog?speed=0 to read a log");
    state->app->add_option("--count", opt->count, "Stop after this many messages (exit 1 if the timeout comes first)");
    state->app->add_option("--timeout", opt->timeout_s, "Stop after this many seconds; 0: no limit");
    state->run = [opt]() {
      installSignalHandlers();
      auto lcm = openLcm(opt->lcm_url);
      long n = 0;
      struct Sub {
        long* n;
        void handle(const lcm::ReceiveBuffer* rb, const std::string& channel) {
          nlohmann::json j = messageJson(rb->data, rb->data_size);
          j["channel"] = channel;
          j["recv_utime"] = rb->recv_utime;
          std::cout << j.dump() << "\n" << std::flush;
          ++*n;
        }
      } sub{&n};
      lcm->subscribe(opt->channel, &Sub::handle, &sub);
      msg::guardUdpmReceive(opt->lcm_url);
      const auto start = std::chrono::steady_clock::now();
      while (!g_stop.load() && (opt->count <= 0 || n < opt->count)) {
        if (opt->timeout_s > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > opt->timeout_s) break;
        if (lcm->handleTimeout(100) < 0) break;  // end of a file:// log
      }
      return opt->count > 0 && n < opt->count ? 1 : 0;
    };
    out.push_back(std::move(cmd));
  }
}

}  // namespace asv::app
