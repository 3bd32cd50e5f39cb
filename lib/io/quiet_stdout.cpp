// SPDX-License-Identifier: GPL-2.0-or-later
#include "io/quiet_stdout.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <mutex>

namespace asv::io {
namespace {
std::mutex& stdoutMutex() {
  static std::mutex m;
  return m;
}
}  // namespace

// The C++ standard streams are synchronised with stdio (the default): flushing stdout covers them.
QuietStdout::QuietStdout() {
  stdoutMutex().lock();
  std::fflush(stdout);
  saved_fd_ = ::dup(STDOUT_FILENO);
  const int null_fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (saved_fd_ >= 0 && null_fd >= 0) ::dup2(null_fd, STDOUT_FILENO);
  if (null_fd >= 0) ::close(null_fd);
}

QuietStdout::~QuietStdout() {
  std::fflush(stdout);
  if (saved_fd_ >= 0) {
    ::dup2(saved_fd_, STDOUT_FILENO);
    ::close(saved_fd_);
  }
  stdoutMutex().unlock();
}

}  // namespace asv::io
