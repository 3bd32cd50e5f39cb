// SPDX-License-Identifier: GPL-2.0-or-later
// asv_test_render_footage DIR FRAMES FPS: the moving tag of support/footage.h (apriltag:36h11:0.1,
// id 0) as DIR/f-K.png, and its camera as DIR/camera.yaml; for the scripted multi-process tests.
#include <cstdio>
#include <exception>
#include <string>

#include "camera/camera_io.h"
#include "support/footage.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s DIR FRAMES FPS\n", argv[0]);
    return 2;
  }
  try {
    const std::filesystem::path dir = argv[1];
    const int frames = std::stoi(argv[2]);
    const double fps = std::stod(argv[3]);
    if (frames < 1 || !(fps > 0)) throw std::invalid_argument("FRAMES >= 1 and FPS > 0 expected");
    std::filesystem::create_directories(dir);
    asv::writeCameraYaml((dir / "camera.yaml").string(), asv::test::footageCamera());
    asv::test::writeTagFootage(dir, "f", asv::parseTargetSpec("apriltag:36h11:0.1:0"), frames, fps);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 2;
  }
  return 0;
}
