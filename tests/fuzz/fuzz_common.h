// SPDX-License-Identifier: GPL-2.0-or-later
// libFuzzer harnesses: the input goes through a reader exactly as a user's file would. An
// asv::Error is the expected answer to garbage; anything else escaping (another exception, a
// crash, a sanitizer report, a leak) is a finding.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "geometry/error.h"

namespace asv::fuzz {

/// The fuzzer's bytes in a file with the given suffix (per process, rewritten each run).
inline std::string toFile(const std::uint8_t* data, std::size_t size, const std::string& suffix) {
  const std::string path = "/tmp/asv_fuzz_" + std::to_string(getpid()) + suffix;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return path;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  return path;
}

template <class F>
void expectOnlyAsvErrors(F&& f) {
  try {
    f();
  } catch (const asv::Error&) {
  }
}

}  // namespace asv::fuzz
