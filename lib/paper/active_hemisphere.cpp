// SPDX-License-Identifier: GPL-2.0-or-later
#include "paper/active_hemisphere.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "geometry/error.h"
#include "geometry/units.h"
#include "sim/active_scenario.h"

namespace asv::paper {

namespace {
JointSettingReconstruction reconstructAt(const ReferenceSetup& paper, const Scenario& sc, const Pose& eMc1_true, const Pose& eMc2_true,
                                         const Pose& eMc1_used, const Pose& eMc2_used) {
  ReferenceSetup truth = paper;
  truth.camera1 = sc.camera1;
  truth.camera2 = sc.camera2;
  truth.eMc1 = eMc1_true;
  truth.eMc2 = eMc2_true;
  const StereoRig used(sc.camera1, sc.camera2, eMc2_used.inverse() * eMc1_used);
  const ReconstructionReport r = reconstructHemisphere(truth, used, eMc1_used, StereoOptions());
  JointSettingReconstruction out;
  out.eMc1_error = distance(eMc1_used, eMc1_true);
  out.c2Mc1_error = distance(eMc2_used.inverse() * eMc1_used, eMc2_true.inverse() * eMc1_true);
  out.max_error_m = r.max_error_m;
  out.not_ok = r.not_ok;
  const auto outside = [](const CameraModel& c, const Eigen::Vector2d& uv) {
    return !(uv.x() >= -0.5 && uv.y() >= -0.5 && uv.x() <= c.width() - 0.5 && uv.y() <= c.height() - 0.5);
  };
  for (const PointError& p : r.points) out.outside_images += outside(sc.camera1, p.uv1) || outside(sc.camera2, p.uv2) ? 1 : 0;
  return out;
}
}  // namespace

ActiveHemisphereResult reconstructHemisphereWithCameraJoints(const ReferenceSetup& paper, const Scenario& sc, int settings, double span_deg,
                                                             std::uint64_t seed, const FixedRig* fixed_rig) {
  if (!sc.active) throw InputError("hemisphere with camera joints: scenario '" + sc.name + "' has no camera joints (camera1_joints / camera2_joints)");
  if (settings < 1) throw InputError("hemisphere with camera joints: at least 1 joint setting, got " + std::to_string(settings));
  if (!(span_deg > 0) || !std::isfinite(span_deg)) throw InputError("hemisphere with camera joints: the span must be an angle > 0 (deg)");
  const ActiveCameras& a = *sc.active;
  ActiveHemisphereResult out;
  out.points = paper.hemispherePoints().size();
  const FixedRig fixed = fixed_rig ? *fixed_rig : FixedRig{sc.eMc1, sc.eMc2};
  out.fixed = reconstructAt(paper, sc, sc.eMc1_true, sc.eMc2_true, fixed.eMc1, fixed.eMc2);
  out.fixed.theta1_rad = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(a.true1.dof()));
  out.fixed.theta2_rad = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(a.true2.dof()));
  out.fixed.fixed_max_error_m = out.fixed.max_error_m;
  out.fixed.ratio = 1.0;
  out.fixed.turned_max_error_m = out.fixed.max_error_m;  // at zero, turning is the identity
  out.fixed.turned_ratio = 1.0;
  out.fixed.fixed_c2Mc1_error = out.fixed.c2Mc1_error;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const CameraMount believed[2] = {a.model(1, sc.eMc1), a.model(2, sc.eMc2)};
  const Pose fixed_error[2] = {sc.eMc1_true.inverse() * fixed.eMc1, sc.eMc2_true.inverse() * fixed.eMc2};
  for (int s = 0; s < settings; ++s) {
    Eigen::VectorXd theta[2];
    Pose used[2], truth[2];
    for (int c = 0; c < 2; ++c) {
      const CameraMount& mount = a.truth(c + 1);
      const std::vector<ScrewJoint> joints = mount.joints();
      theta[c] = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(joints.size()));
      for (std::size_t j = 0; j < joints.size(); ++j) {
        const JointLimits& l = joints[j].limits;
        const double reach = std::min({span_deg * kRadPerDeg, 0.8 * l.position_max, -0.8 * l.position_min});
        theta[c][static_cast<Eigen::Index>(j)] = reach > 0 ? reach * u(rng) : 0.0;
      }
      truth[c] = mount.eMc(theta[c]);
      used[c] = believed[c].eMc(a.believed(c + 1, a.encoders[c].read(theta[c], rng)));
    }
    JointSettingReconstruction r = reconstructAt(paper, sc, truth[0], truth[1], used[0], used[1]);
    r.theta1_rad = theta[0];
    r.theta2_rad = theta[1];
    const JointSettingReconstruction as_fixed = reconstructAt(paper, sc, truth[0], truth[1], truth[0] * fixed_error[0], truth[1] * fixed_error[1]);
    r.fixed_max_error_m = as_fixed.max_error_m;
    r.fixed_c2Mc1_error = as_fixed.c2Mc1_error;
    r.ratio = r.fixed_max_error_m > 0 ? r.max_error_m / r.fixed_max_error_m : INFINITY;
    const Pose turned[2] = {fixed.eMc1 * sc.eMc1_true.inverse() * truth[0], fixed.eMc2 * sc.eMc2_true.inverse() * truth[1]};
    r.turned_max_error_m = reconstructAt(paper, sc, truth[0], truth[1], turned[0], turned[1]).max_error_m;
    r.turned_ratio = r.turned_max_error_m > 0 ? r.max_error_m / r.turned_max_error_m : INFINITY;
    out.worst_turned_ratio = std::max(out.worst_turned_ratio, r.turned_ratio);
    out.worst_max_error_m = std::max(out.worst_max_error_m, r.max_error_m);
    out.worst_ratio = std::max(out.worst_ratio, r.ratio);
    out.settings.push_back(r);
  }
  return out;
}

ActiveCalibrationRun calibrateActiveCamerasInSimulation(const Scenario& scenario, const RigCalibrationResult& rig, const ActiveCalibrationOptions& options,
                                                        std::vector<ActiveRigView>& views, const ReferenceSetup* paper) {
  if (!scenario.active) throw InputError("camera-joint calibration: the scenario has no camera joints");
  if (options.joints.settings % 2 == 0) throw InputError("--joint-settings " + std::to_string(options.joints.settings) + ": expected an odd count");
  Scenario calibrated = scenario;
  calibrated.eMc1 = rig.eMc1;
  calibrated.eMc2 = rig.eMc2;
  ActiveCalibrationRun run;
  run.joints = calibrateCameraJointsInSimulation(calibrated, options.joints, options.refine_together ? &views : nullptr);
  if (!options.refine_together) {
    applyJointCalibration(calibrated, run.joints);
  } else {
    run.together = refineActiveRigInSimulation(calibrated, run.joints, views, options.together);
    applyActiveRigCalibration(calibrated, *run.together);
    run.joints = run.together->joints;
  }
  if (paper && options.hemisphere_settings > 0) {
    if (options.exact_encoders) {
      auto exact = std::make_shared<ActiveCameras>(*calibrated.active);
      for (CameraEncoders& e : exact->encoders) e.noise_sigma_rad.setZero();
      calibrated.active = exact;
    }
    const FixedRig fixed{rig.eMc1, rig.eMc2};
    run.hemisphere = reconstructHemisphereWithCameraJoints(*paper, calibrated, options.hemisphere_settings, options.joints.span_deg,
                                                           options.joints.seed, &fixed);
  }
  return run;
}

}  // namespace asv::paper
