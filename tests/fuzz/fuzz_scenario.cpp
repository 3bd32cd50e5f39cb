// SPDX-License-Identifier: GPL-2.0-or-later
// The servo scenario YAML through loadScenario. The input is written where the default scenario
// lives relative to the robot and camera files (../robots, ../cameras link to the source tree's),
// so a mutated default scenario gets past the file references into its fields.
#include <filesystem>
#include <fstream>

#include "fuzz_common.h"
#include "sim/simulation.h"

namespace {
std::string scenarioFile() {
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path() / ("asv_fuzz_scenario_" + std::to_string(getpid()));
  fs::create_directories(root / "scenario");
  for (const char* d : {"robots", "cameras"}) {
    std::error_code ec;
    fs::create_directory_symlink(fs::path(ASV_SOURCE_DIR) / "config" / d, root / d, ec);
  }
  return (root / "scenario" / "input.yaml").string();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string file = scenarioFile();
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  asv::fuzz::expectOnlyAsvErrors([&] { asv::loadScenario(file); });
  return 0;
}
