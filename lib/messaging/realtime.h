// SPDX-License-Identifier: GPL-2.0-or-later
// Real-time scheduling of a node process, in the two steps the nodes need (see lockMemory).
#pragma once

#include <string>

namespace asv::msg {

/// Step one: lock the process's memory (mlockall, current and future pages) while the node still
/// runs at normal priority - faulting every page in is kernel work that must not run at a
/// real-time priority, where it would starve ksoftirqd (which delivers loopback packets) and the
/// other nodes' packets would be dropped. Throws asv::InputError for a priority outside 1..99 and
/// asv::Error when the system refuses: a node asked to run real-time must not quietly run without it.
/// `who` names the process in the messages.
void lockMemory(int priority, const std::string& who);

/// Step two, once the node is made: SCHED_FIFO at `priority` for every thread of the process
/// (LCM's receive thread, started by the first subscription, included; threads started later
/// inherit it) and a 1 us timer slack. Throws asv::Error naming the system's refusal.
void enterFifo(int priority, const std::string& who);

}  // namespace asv::msg
