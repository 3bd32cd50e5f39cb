// SPDX-License-Identifier: GPL-2.0-or-later
#include "sim/active_scenario.h"

namespace asv {

Eigen::VectorXd CameraEncoders::read(const Eigen::VectorXd& theta, std::mt19937_64& rng) const {
  Eigen::VectorXd r = theta;
  std::normal_distribution<double> n(0.0, 1.0);
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    if (i < zero_offset_rad.size()) r[i] += zero_offset_rad[i];
    if (i < noise_sigma_rad.size() && noise_sigma_rad[i] > 0) r[i] += noise_sigma_rad[i] * n(rng);
  }
  return r;
}

}  // namespace asv
