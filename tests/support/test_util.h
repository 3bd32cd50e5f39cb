// SPDX-License-Identifier: GPL-2.0-or-later
// Small factories and comparisons shared by the unit tests.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>
#include <string>

#include "geometry/pose.h"

namespace asv::test {

inline std::string sourcePath(const std::string& relative) { return std::string(ASV_SOURCE_DIR) + "/" + relative; }
/// A file of data/visp (ViSP's real recordings shipped with the repository, see data/visp/README.md).
inline std::string datasetPath(const std::string& relative) { return std::string(ASV_DATASETS_DIR) + "/" + relative; }

/// Uniformly random unit quaternion (Shoemake), seeded by the caller's engine.
inline Quaternion randomQuaternion(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u1 = u(rng), u2 = 2 * M_PI * u(rng), u3 = 2 * M_PI * u(rng);
  return {std::sqrt(u1) * std::cos(u3), std::sqrt(1 - u1) * std::sin(u2), std::sqrt(1 - u1) * std::cos(u2),
          std::sqrt(u1) * std::sin(u3)};
}

inline Eigen::Vector3d randomUnitVector(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d v(n(rng), n(rng), n(rng));
  return v.normalized();
}

inline Pose randomPose(std::mt19937_64& rng, double max_translation = 1.0) {
  std::uniform_real_distribution<double> u(-max_translation, max_translation);
  return {randomQuaternion(rng), Eigen::Vector3d(u(rng), u(rng), u(rng))};
}

/// Max absolute difference between two matrices of the same shape.
template <typename A, typename B>
double maxAbsDiff(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

}  // namespace asv::test
