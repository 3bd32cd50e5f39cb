// SPDX-License-Identifier: GPL-2.0-or-later
// Synthetic eye-in-hand data sets for tests and benchmarks: N flange poses whose camera lies on a
// hemisphere 0.4-0.6 m from the target and looks at it, consecutive views rotating 10-40 deg
// relative to each other, Gaussian noise on every rMe and cMo. Seeded and deterministic.
#pragma once

#include <cstdint>
#include <vector>

#include "geometry/pose.h"

namespace asv {

struct SyntheticHandEyeOptions {
  int views = 20;
  double rotation_noise_deg = 0.0;    ///< sigma of each theta-u component of the rotation noise
  double translation_noise_mm = 0.0;  ///< sigma of each translation component
  std::uint64_t seed = 1;
  Pose eMc;                           ///< true hand-eye transform
  Pose rMo;                           ///< true target pose in the robot base
};

struct SyntheticHandEye {
  std::vector<Pose> rMe, cMo;             ///< noisy
  std::vector<Pose> rMe_true, cMo_true;   ///< exact
  Pose eMc, rMo;
};

/// Default truth: eMc with a 5 deg rotation and 0.1 m offset, rMo 0.6 m in front of the base.
SyntheticHandEyeOptions defaultSyntheticOptions();
/// eMc rotated by `angle_deg` about a fixed oblique axis (170 and 180 deg are the hard cases).
Pose syntheticEMc(double angle_deg);
/// Throws asv::InputError for views < 3 or negative noise.
SyntheticHandEye makeSyntheticHandEye(const SyntheticHandEyeOptions& options);

}  // namespace asv
