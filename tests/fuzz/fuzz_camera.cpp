// SPDX-License-Identifier: GPL-2.0-or-later
// Camera files through readCamera (it tells ViSP XML, OpenCV FileStorage, Kalibr camchains and asv
// YAML apart by suffix and content); the corpus holds a seed of each.
#include "camera/camera_io.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string xml = asv::fuzz::toFile(data, size, "_camera.xml");
  asv::fuzz::expectOnlyAsvErrors([&] { asv::readCamera(xml); });
  const std::string yaml = asv::fuzz::toFile(data, size, "_camera.yaml");
  asv::fuzz::expectOnlyAsvErrors([&] { asv::readCamera(yaml); });
  return 0;
}
