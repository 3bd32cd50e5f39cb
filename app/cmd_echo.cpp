// SPDX-License-Identifier: GPL-2.0-or-later
// asv echo CHANNEL_REGEX: our messages as JSON lines, from a live bus or a file:// log.
#include <chrono>
#include <iostream>

#include "common.h"
#include "messaging/message_json.h"
#include "messaging/node.h"
#include "messaging/udpm_guard.h"

namespace asv::app {

void addEcho(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  struct Options {
    std::string channel, lcm_url;
    long count = 0;
    double timeout_s = 0;
  };
  auto opt = std::make_shared<Options>();
  cmd->app = root.add_subcommand("echo", "Decode and print asv messages on a channel (a regular expression), one JSON line each");
  cmd->app->add_option("channel", opt->channel, "Channel name or regular expression, e.g. 'ASV_.*'")->required();
  cmd->app->add_option("--lcm-url", opt->lcm_url, "LCM URL, e.g. file://run.lcmlog?speed=0 to read a log");
  cmd->app->add_option("--count", opt->count, "Stop after this many messages (exit 1 if the timeout comes first)");
  cmd->app->add_option("--timeout", opt->timeout_s, "Stop after this many seconds; 0: no limit");
  cmd->run = [opt]() {
    const std::atomic<bool>& stop = installStopSignals();
    auto lcm = msg::openLcm(opt->lcm_url);
    long n = 0;
    struct Sub {
      long* n;
      void handle(const lcm::ReceiveBuffer* rb, const std::string& channel) {
        nlohmann::json j = msg::messageJson(rb->data, rb->data_size);
        j["channel"] = channel;
        j["recv_utime"] = rb->recv_utime;
        std::cout << json::dump(j) << "\n" << std::flush;
        ++*n;
      }
    } sub{&n};
    lcm->subscribe(opt->channel, &Sub::handle, &sub);
    msg::guardUdpmReceive(opt->lcm_url);
    const auto start = std::chrono::steady_clock::now();
    while (!stop.load() && (opt->count <= 0 || n < opt->count)) {
      if (opt->timeout_s > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > opt->timeout_s) break;
      if (lcm->handleTimeout(100) < 0) break;  // end of a file:// log
    }
    return opt->count > 0 && n < opt->count ? 1 : 0;
  };
  out.push_back(std::move(cmd));
}

}  // namespace asv::app
