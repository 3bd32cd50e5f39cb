// SPDX-License-Identifier: GPL-2.0-or-later
// Position-based visual servoing with ViSP's vpServo (EYEINHAND_CAMERA, vpFeatureTranslation(cdMc)
// + vpFeatureThetaU(cdRc), adaptive gain as in ViSP's PBVS tutorial), the camera twist mapped to
// joint velocities by damped least squares on the screw Jacobian, with velocity saturation and
// position limits. The simulated arm integrates the joint velocities.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "geometry/pose.h"
#include "robot/screw_chain.h"

namespace asv {

struct PbvsOptions {
  double gain_at_zero = 4.0, gain_at_infinity = 0.4, gain_slope_at_zero = 30.0;  ///< vpAdaptiveGain, ViSP's tutorial values
  double damping = 0.01;               ///< damped least squares lambda
  double max_rotation_deg = 178.0;     ///< guard: a larger error rotation is shortened to this (theta-u is ambiguous at pi)
};

class PbvsController {
 public:
  PbvsController(const ScrewChain& robot, const Pose& eMc, const Pose& cdMo, const PbvsOptions& options = {});
  ~PbvsController();
  PbvsController(const PbvsController&) = delete;
  PbvsController& operator=(const PbvsController&) = delete;

  /// Camera twist (v, omega) in the camera frame for the measured cMo.
  Eigen::Matrix<double, 6, 1> cameraVelocity(const Pose& cMo_measured);
  /// Joint velocities for a camera twist at joints q: DLS on eJe, saturated to the velocity limits
  /// (uniform scaling keeps the direction), zero for joints that would leave their position limits.
  Eigen::VectorXd jointVelocities(const Eigen::VectorXd& q, const Eigen::Matrix<double, 6, 1>& v_c, double dt) const;
  /// cdMc for a measured cMo.
  Pose error(const Pose& cMo_measured) const { return cdMo_ * cMo_measured.inverse(); }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  const ScrewChain& robot_;
  Pose eMc_, cdMo_;
  PbvsOptions options_;
};

}  // namespace asv
