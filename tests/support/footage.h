// SPDX-License-Identifier: GPL-2.0-or-later
// Rendered footage whose true poses are known: a tag moving in front of a 640x480 camera, written
// as numbered PNG images (the tests of the frame sources, the footage tracker and its nodes).
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <visp3/io/vpImageIo.h>

#include "camera/camera_model.h"
#include "geometry/pose.h"
#include "vision/renderer.h"

namespace asv::test {

/// A tag moving on a circle of 6 cm at 0.4 Hz, 0.6 m in front of the camera, turning as it goes.
inline Pose trueCMo(double t) {
  const double w = 2 * M_PI * 0.4;
  const Eigen::Vector3d p(0.06 * std::cos(w * t), 0.04 * std::sin(w * t), 0.6 + 0.03 * std::sin(0.5 * w * t));
  const Quaternion q = Quaternion::fromAxisAngle(Eigen::Vector3d(1, 0, 0), M_PI + 0.25 * std::sin(w * t)) *
                       Quaternion::fromAxisAngle(Eigen::Vector3d(0, 1, 0), 0.2 * std::cos(w * t));
  return Pose(q, p);
}

/// An empty directory DIR = the temp directory / name (what was there is removed).
inline std::filesystem::path freshDir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline CameraModel footageCamera() { return CameraModel(600.0, 1.0, 320.0, 240.0, LensDistortion(), 640, 480); }

/// Frames 0 .. frames-1 of the moving tag at `fps`, seen from camera frame {c} = cMc1 {c1}, as
/// DIR/PREFIX-K.png, with sensor noise of 1 gray level (seed seed0 + K).
inline void writeTagFootage(const std::filesystem::path& dir, const std::string& prefix, const TargetSpec& tag, int frames, double fps,
                            const Pose& cMc1 = Pose(), std::uint64_t seed0 = 1) {
  const TagRenderer renderer(tag, 0);
  const CameraModel cam = footageCamera();
  RenderOptions ro;
  ro.noise_sigma = 1.0;
  for (int k = 0; k < frames; ++k) {
    ro.seed = seed0 + static_cast<std::uint64_t>(k);
    vpImageIo::write(renderer.render(cam, cMc1 * trueCMo(k / fps), ro), (dir / (prefix + "-" + std::to_string(k) + ".png")).string());
  }
}

}  // namespace asv::test
