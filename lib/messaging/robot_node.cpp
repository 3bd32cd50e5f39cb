// SPDX-License-Identifier: GPL-2.0-or-later
// RobotNode (node.h): the simulated arm, its joint states and the commands' watchdog.
#include "messaging/node.h"

#include <algorithm>
#include <cmath>

#include "geometry/error.h"

namespace asv::msg {

RobotNode::RobotNode(lcm::LCM& lcm, Channels ch, const Scenario& scenario, double rate_hz, double watchdog_s)
    : Node(lcm, std::move(ch)), sc_(scenario), arm_(sc_.robot, sc_.q0) {
  if (!(rate_hz >= 1 && rate_hz <= 10000)) throw InputError("robot node: --rate " + std::to_string(rate_hz) + " Hz, expected 1..10000");
  if (!(watchdog_s > 0 && watchdog_s <= 10)) throw InputError("robot node: watchdog " + std::to_string(watchdog_s) + " s, expected (0, 10]");
  period_us_ = static_cast<std::int64_t>(std::llround(1e6 / rate_hz));
  watchdog_us_ = static_cast<std::int64_t>(std::llround(watchdog_s * 1e6));
  arm_.setShaping(scenario.command_shaping);
  subscribe<asv::joint_command_t>(ch_.joint_command, [this](const asv::joint_command_t& m, std::int64_t recv) {
    const JointCommand c = fromMessage(m, sc_.robot.dof());
    if (!commands_.accept(c.seq)) {
      ++counters_.stale;
      return;
    }
    arm_.command(c.qdot);
    last_command_recv_ = recv;
    stopped_ = false;
  }, 300);
}

std::int64_t RobotNode::tick(std::int64_t now) {
  if (last_tick_ == 0) last_tick_ = next_publish_ = now;
  if (now - last_command_recv_ > watchdog_us_) {
    arm_.stop();
    stopped_ = true;
  }
  arm_.step(static_cast<double>(now - last_tick_) * 1e-6);
  last_tick_ = now;
  if (now >= next_publish_) {
    JointState s;
    s.utime = now;
    s.seq = seq_++;
    s.q = arm_.encoders();  // what a real arm reports (the ideal arm's are exact)
    s.qdot = arm_.qdot();
    s.stopped = stopped_ || arm_.aborted();
    publish(ch_.joint_state, toMessage(s));
    next_publish_ += period_us_;
    if (next_publish_ <= now) next_publish_ = now + period_us_;
  }
  std::int64_t wake = next_publish_;
  const std::int64_t watchdog_at = last_command_recv_ + watchdog_us_ + 1;
  if (watchdog_at > now) wake = std::min(wake, watchdog_at);
  return wake;
}

}  // namespace asv::msg
