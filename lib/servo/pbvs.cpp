// SPDX-License-Identifier: GPL-2.0-or-later
#include "servo/pbvs.h"

#include <Eigen/Dense>
#include <cmath>
#include <visp3/core/vpVelocityTwistMatrix.h>
#include <visp3/visual_features/vpFeatureThetaU.h>
#include <visp3/visual_features/vpFeatureTranslation.h>
#include <visp3/vs/vpAdaptiveGain.h>
#include <visp3/vs/vpServo.h>

#include "geometry/error.h"
#include "geometry/visp_bridge.h"
#include "geometry/units.h"

namespace asv {

struct PbvsController::Impl {
  vpServo task;
  vpFeatureTranslation t{vpFeatureTranslation::cdMc};
  vpFeatureThetaU tu{vpFeatureThetaU::cdRc};
};

PbvsController::PbvsController(const ScrewChain& robot, const Pose& eMc, const Pose& cdMo, const PbvsOptions& options)
    : impl_(std::make_unique<Impl>()), robot_(robot), eMc_(eMc), cdMo_(cdMo), options_(options) {
  impl_->task.setServo(vpServo::EYEINHAND_CAMERA);
  impl_->task.setInteractionMatrixType(vpServo::CURRENT);
  impl_->task.setLambda(vpAdaptiveGain(options.gain_at_zero, options.gain_at_infinity, options.gain_slope_at_zero));
  impl_->t.buildFrom(vpHomogeneousMatrix());
  impl_->tu.buildFrom(vpHomogeneousMatrix());
  impl_->task.addFeature(impl_->t);
  impl_->task.addFeature(impl_->tu);
}

PbvsController::~PbvsController() = default;

Eigen::Matrix<double, 6, 1> PbvsController::cameraVelocity(const Pose& cMo_measured) {
  Pose cdMc = error(cMo_measured);
  // Guard (ViSP's PBVS tutorial): theta-u flips near pi; shorten the rotation so the sign is stable.
  const AxisAngle aa = cdMc.q.toAxisAngle();
  const double max_angle = options_.max_rotation_deg * kRadPerDeg;
  if (aa.angle > max_angle) cdMc.q = Quaternion::fromAxisAngle(aa.axis, max_angle);
  const vpHomogeneousMatrix M = visp::toVisp(cdMc);
  impl_->t.buildFrom(M);
  impl_->tu.buildFrom(M);
  const vpColVector v = impl_->task.computeControlLaw();
  Eigen::Matrix<double, 6, 1> out;
  for (int i = 0; i < 6; ++i) out[i] = v[static_cast<unsigned>(i)];
  if (!out.allFinite()) throw DegenerateError("PBVS: the control law returned a non-finite velocity");
  return out;
}

Eigen::VectorXd PbvsController::jointVelocities(const Eigen::VectorXd& q, const Eigen::Matrix<double, 6, 1>& v_c, double dt) const {
  // Camera twist -> end-effector twist: v_e = eVc v_c.
  const vpVelocityTwistMatrix eVc(visp::toVisp(eMc_));
  vpColVector vc(6);
  for (unsigned i = 0; i < 6; ++i) vc[i] = v_c[static_cast<Eigen::Index>(i)];
  const vpColVector ve = eVc * vc;
  Eigen::Matrix<double, 6, 1> v_e;
  for (unsigned i = 0; i < 6; ++i) v_e[static_cast<Eigen::Index>(i)] = ve[i];
  const Jacobian J = robot_.jacobianTool(q);
  const Eigen::MatrixXd JJt = J * J.transpose() + options_.damping * options_.damping * Eigen::MatrixXd::Identity(6, 6);
  Eigen::VectorXd qdot = J.transpose() * JJt.ldlt().solve(v_e);
  // Saturation: one scale for all joints keeps the Cartesian direction.
  double scale = 1.0;
  for (std::size_t i = 0; i < robot_.dof(); ++i) {
    const double vmax = robot_.joints()[i].limits.velocity_max;
    scale = std::min(scale, vmax / std::max(std::abs(qdot[static_cast<Eigen::Index>(i)]), 1e-300));
  }
  qdot *= scale;
  for (std::size_t i = 0; i < robot_.dof(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    const JointLimits& l = robot_.joints()[i].limits;
    const double next = q[k] + qdot[k] * dt;
    if ((next > l.position_max && qdot[k] > 0) || (next < l.position_min && qdot[k] < 0)) qdot[k] = 0.0;
  }
  return qdot;
}

}  // namespace asv
