// SPDX-License-Identifier: GPL-2.0-or-later
// Hand-eye data sets the tests share.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "calibration/synthetic.h"
#include "geometry/pose.h"

namespace asv::test {

struct OneAxisMotions {
  std::vector<Pose> rMe, cMo;
  Pose eMc;
};

/// 12 views whose motions all rotate mostly about the camera's z axis (at most 2 deg about
/// anything else), noise 0.05 deg / 0.2 mm: eMc's translation along that axis is barely determined.
inline OneAxisMotions oneAxisMotions(unsigned seed) {
  OneAxisMotions out;
  out.eMc = syntheticEMc(5.0);
  const Pose rMo(Quaternion(), Eigen::Vector3d(0.6, 0.1, -0.2));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 12; ++i) {
    const Quaternion spin = Quaternion::fromRotationVector(Eigen::Vector3d(0.035 * u(rng), 0.035 * u(rng), 1.2 * u(rng)));
    const Pose oMc(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitX(), M_PI) * spin, Eigen::Vector3d(0.02 * u(rng), 0.02 * u(rng), 0.5));
    const Pose c = oMc.inverse();
    const Pose e = rMo * oMc * out.eMc.inverse();
    const auto noisy = [&](const Pose& p) {
      return Pose(p.q * Quaternion::fromRotationVector(Eigen::Vector3d(g(rng), g(rng), g(rng)) * 0.05 * M_PI / 180),
                  p.t + Eigen::Vector3d(g(rng), g(rng), g(rng)) * 2e-4);
    };
    out.rMe.push_back(noisy(e));
    out.cMo.push_back(noisy(c));
  }
  return out;
}

}  // namespace asv::test
