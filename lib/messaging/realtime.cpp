// SPDX-License-Identifier: GPL-2.0-or-later
#include "messaging/realtime.h"

#include <dirent.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "geometry/error.h"

namespace asv::msg {

void lockMemory(int priority, const std::string& who) {
  if (priority < 1 || priority > 99) {
    throw InputError(who + ": --rt-priority " + std::to_string(priority) + ", expected 1..99 (0: normal scheduling)");
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    throw Error(who + ": --rt-priority: mlockall failed: " + std::strerror(errno) + " (needs CAP_IPC_LOCK or a memlock limit, see ulimit -l)");
  }
}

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

}  // namespace asv::msg
