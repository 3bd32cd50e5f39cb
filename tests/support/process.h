// SPDX-License-Identifier: GPL-2.0-or-later
// Runs a shell command line and collects its stdout and exit code (the integration tests).
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace asv::test {

struct CommandResult {
  int code = -1;  ///< exit code, -1 if it did not exit normally
  std::string out;
};

inline CommandResult runShell(const std::string& command_line) {
  CommandResult r;
  FILE* p = popen(command_line.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace asv::test
