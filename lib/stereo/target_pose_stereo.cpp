// SPDX-License-Identifier: GPL-2.0-or-later
#include "stereo/target_pose_stereo.h"

#include <cmath>

#include "numerics/least_squares.h"

#include "geometry/error.h"

namespace asv {

StereoTargetPose stereoTargetPose(const StereoRig& rig, const std::vector<Eigen::Vector3d>& object,
                                  const std::vector<Eigen::Vector2d>& pixels1, const std::vector<Eigen::Vector2d>& pixels2,
                                  const StereoOptions& options) {
  if (object.size() != pixels1.size() || object.size() != pixels2.size()) {
    throw InputError("stereo target pose: " + std::to_string(object.size()) + " object points but " +
                     std::to_string(pixels1.size()) + " and " + std::to_string(pixels2.size()) + " pixels");
  }
  std::vector<Eigen::Vector3d> a, b;
  for (std::size_t i = 0; i < object.size(); ++i) {
    const StereoPoint p = reconstruct(rig, pixels1[i], pixels2[i], options);
    if (p.status != PointStatus::Ok && p.status != PointStatus::NearSingular) continue;
    a.push_back(object[i]);
    b.push_back(p.P_c1);
  }
  if (a.size() < 3) {
    throw DegenerateError("stereo target pose: only " + std::to_string(a.size()) + " of " + std::to_string(object.size()) +
                          " points reconstruct (need 3)");
  }
  const AbsoluteOrientation ao = absoluteOrientation(a, b);
  StereoTargetPose out{ao.bMa, ao.rms_m, a.size(), 0.0, 0.0};
  // Refinement: the pose minimising the reprojection error of every point in both images (the
  // distorted camera models, the rig fixed), from the absolute-orientation start. Triangulated
  // points weigh depth poorly; the images do not.
  const Pose start = ao.bMa;
  const auto residuals = [&](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd*) {
    const Pose c1Mo(Quaternion::fromRotationVector(x.head<3>()) * start.q, start.t + x.tail<3>());
    const Pose c2Mo = rig.c2Mc1() * c1Mo;
    r.resize(static_cast<Eigen::Index>(4 * object.size()));
    for (std::size_t i = 0; i < object.size(); ++i) {
      Eigen::Vector2d uv1, uv2;
      const bool ok = rig.camera1().project(c1Mo.act(object[i]), uv1) && rig.camera2().project(c2Mo.act(object[i]), uv2);
      const auto k = static_cast<Eigen::Index>(4 * i);
      if (!ok) {
        r.segment<4>(k).setConstant(1e6);  // a point leaving a camera's domain: a wall, not a NaN
        continue;
      }
      r.segment<2>(k) = uv1 - pixels1[i];
      r.segment<2>(k + 2) = uv2 - pixels2[i];
    }
  };
  Eigen::VectorXd r0;
  residuals(Eigen::VectorXd::Zero(6), r0, nullptr);
  out.initial_reprojection_rms_px = std::sqrt(r0.squaredNorm() / (0.5 * static_cast<double>(r0.size())));
  if (!options.refine || !r0.allFinite() || r0.maxCoeff() >= 1e6) {
    out.reprojection_rms_px = out.initial_reprojection_rms_px;
    return out;
  }
  LmOptions lm;
  lm.max_iterations = 20;
  lm.finite_difference_step = 1e-8;
  const LmResult fit = levenbergMarquardt(residuals, Eigen::VectorXd::Zero(6), false, lm);
  const Pose refined(Quaternion::fromRotationVector(fit.x.head<3>()) * start.q, start.t + fit.x.tail<3>());
  if (fit.final_cost <= fit.initial_cost && refined.t.allFinite()) out.c1Mo = Pose(refined.q.normalized(), refined.t);
  out.reprojection_rms_px = std::sqrt(2.0 * std::min(fit.final_cost, fit.initial_cost) / (0.5 * static_cast<double>(r0.size())));
  return out;
}

}  // namespace asv
