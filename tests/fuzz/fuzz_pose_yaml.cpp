// SPDX-License-Identifier: GPL-2.0-or-later
// ViSP pose YAML (pose_fPe_%d.yaml / pose_cPo_%d.yaml) through readVispPoseYaml.
#include "calibration/dataset_io.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string file = asv::fuzz::toFile(data, size, "_pose.yaml");
  asv::fuzz::expectOnlyAsvErrors([&] { asv::readVispPoseYaml(file); });
  return 0;
}
