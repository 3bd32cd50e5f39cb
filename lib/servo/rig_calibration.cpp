// SPDX-License-Identifier: GPL-2.0-or-later
#include "servo/rig_calibration.h"

#include <Eigen/Dense>
#include <cmath>
#include <future>
#include <random>
#include <sstream>

#include "calibration/second_camera.h"
#include "geometry/error.h"
#include "robot/inverse_kinematics.h"
#include "vision/detector.h"
#include "vision/target_pose.h"
#include "geometry/units.h"

namespace asv {
RigCalibrationResult calibrateRigInSimulation(const Scenario& sc, const RigCalibrationOptions& o) {
  if (o.grid.kind != TargetSpec::Kind::AprilGrid) throw InputError("rig calibration: the target must be an AprilGrid");
  if (o.views < 3) throw InputError("rig calibration: at least 3 views, got " + std::to_string(o.views));
  // The grid frame {o}: its centre where the scenario's tag is (same orientation) unless given.
  const Eigen::Vector3d centre_o = aprilGridCentre(o.grid);
  const Pose rMo = o.grid_at_tag ? sc.rMo * Pose(Quaternion(), -centre_o) : o.rMo;
  const Eigen::Vector3d centre_r = rMo.act(centre_o);
  const Eigen::Vector3d normal_r = rMo.q.rotate(Eigen::Vector3d::UnitZ());  // out of the printed face

  const TagRenderer renderer(o.grid);
  // Noisy renders: segment quads on a blurred copy (corners refined on the original image).
  const double quad_sigma = o.render.noise_sigma > 0 ? 0.8 : 0.0;
  AprilTagDetector detector1(o.grid, true, 2.0, quad_sigma), detector2(o.grid, true, 2.0, quad_sigma);
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);

  RigCalibrationResult out;
  std::vector<Pose> rMe_views, c1Mo, c2Mo;
  double sq[2] = {0, 0};
  int npts[2] = {0, 0};
  Eigen::VectorXd q = sc.q0;
  for (int v = 0; v < o.views; ++v) {
    // A camera-1 pose looking at the grid centre from the printed side.
    const double tilt = o.tilt_max_deg * kRadPerDeg * std::sqrt(u(rng)), azimuth = 2 * M_PI * u(rng);
    const double dist = o.distance_min_m + (o.distance_max_m - o.distance_min_m) * u(rng);
    const Eigen::Vector3d any = std::abs(normal_r.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d e1 = normal_r.cross(any).normalized(), e2 = normal_r.cross(e1);
    const Eigen::Vector3d dir = std::cos(tilt) * normal_r + std::sin(tilt) * (std::cos(azimuth) * e1 + std::sin(azimuth) * e2);
    const Eigen::Vector3d position = centre_r + dist * dir;
    // Optical axis towards the centre; the image x axis near the scenario's desired one, rolled.
    const Eigen::Vector3d z = -dir;
    const Eigen::Vector3d x_ref = (rMo.q * sc.cdMo.q.conjugate()).rotate(Eigen::Vector3d::UnitX());  // camera x at the goal
    Eigen::Vector3d x = (x_ref - x_ref.dot(z) * z).normalized();
    const double roll = o.roll_max_deg * kRadPerDeg * (2 * u(rng) - 1);
    x = Quaternion::fromAxisAngle(z, roll).rotate(x);
    Eigen::Matrix3d R;
    R << x, z.cross(x), z;
    const Pose rMc1(Quaternion::fromRotationMatrix(R), position);
    const Pose rMe_goal = rMc1 * sc.eMc1_true.inverse();
    Eigen::VectorXd qv;
    if (!inverseKinematics(sc.robot, rMe_goal, q, qv) && !inverseKinematics(sc.robot, rMe_goal, sc.q0, qv)) {
      ++out.views_unreachable;
      continue;
    }
    q = qv;
    const Pose rMe = sc.robot.forwardKinematics(q);
    // Both cameras: render (TRUE rig), detect, grid pose from the undistorted corners.
    std::optional<Pose> cMo[2];
    std::vector<double> residuals[2];
    const auto observe = [&](int k, const CameraModel& cam, const Pose& eMc, AprilTagDetector& det) {
      RenderOptions ro = o.render;
      ro.seed = o.render.seed + static_cast<std::uint64_t>(v) * 2 + static_cast<std::uint64_t>(k);
      const Pose cMo_true = (rMe * eMc).inverse() * rMo;
      const vpImage<unsigned char> I = renderer.render(cam, cMo_true, ro);
      std::vector<Eigen::Vector3d> object;
      std::vector<Eigen::Vector2d> pixels, normalised;
      if (aprilGridCorrespondences(o.grid, det.detect(I), object, pixels) < 4) return;
      for (const Eigen::Vector2d& p : pixels) normalised.push_back(cam.undistortToNormalized(p));
      // vpPose in normalised coordinates (a unit pinhole): the paper's distortion model is exact here.
      const TargetPose tp = estimateTargetPose(object, normalised, vpCameraParameters(1.0, 1.0, 0.0, 0.0));
      cMo[k] = tp.cMo;
      for (std::size_t i = 0; i < object.size(); ++i) {
        Eigen::Vector2d uv;
        if (cam.project(tp.cMo.act(object[i]), uv)) residuals[k].push_back((uv - pixels[i]).squaredNorm());
      }
    };
    auto second = std::async(std::launch::async, [&] { observe(1, sc.camera2, sc.eMc2_true, detector2); });
    observe(0, sc.camera1, sc.eMc1_true, detector1);
    second.get();
    if (!cMo[0] || !cMo[1]) {
      ++out.views_unseen;
      continue;
    }
    rMe_views.push_back(rMe);
    c1Mo.push_back(*cMo[0]);
    c2Mo.push_back(*cMo[1]);
    for (int k = 0; k < 2; ++k) {
      for (double r2 : residuals[k]) sq[k] += r2;
      npts[k] += static_cast<int>(residuals[k].size());
    }
  }
  for (int k = 0; k < 2; ++k) out.reprojection_rms_px[k] = npts[k] ? std::sqrt(sq[k] / npts[k]) : 0.0;
  out.views_used = static_cast<int>(rMe_views.size());
  if (out.views_used < 3) {
    throw DegenerateError("rig calibration: " + std::to_string(out.views_used) + " usable views of " + std::to_string(o.views) + " (" +
                          std::to_string(out.views_unreachable) + " unreachable, " + std::to_string(out.views_unseen) +
                          " where a camera saw fewer than 4 tags); at least 3 are needed");
  }
  out.hand_eye1 = calibrateHandEye(rMe_views, c1Mo, HandEyeSetup::EyeInHand, o.hand_eye);
  out.hand_eye2 = calibrateHandEye(rMe_views, c2Mo, HandEyeSetup::EyeInHand, o.hand_eye);
  out.eMc1 = out.hand_eye1.X;
  const SecondCameraResult second = calibrateSecondCamera(out.eMc1, c1Mo, c2Mo);
  out.c2Mc1 = second.c2Mc1;
  out.eMc2 = second.eMc2;
  out.error_eMc1 = distance(out.eMc1, sc.eMc1_true);
  out.error_eMc2 = distance(out.eMc2, sc.eMc2_true);
  out.error_c2Mc1 = distance(out.c2Mc1, sc.eMc2_true.inverse() * sc.eMc1_true);
  return out;
}

void runScenarioCalibration(Scenario& s) {
  if (!s.calibration_to_run) return;
  const RigCalibrationOptions o = *s.calibration_to_run;
  RigCalibrationResult r = calibrateRigInSimulation(s, o);
  s.eMc1 = r.eMc1;
  s.eMc2 = r.eMc2;
  std::ostringstream note;
  note.precision(3);
  note << "asv's simulated calibration run (" << r.views_used << " AprilGrid views, image noise " << o.render.noise_sigma
       << " gray levels): eMc1 off by " << r.error_eMc1.rotation_rad * kDegPerRad << " deg / " << r.error_eMc1.translation_m * 1e3
       << " mm, c2Mc1 by " << r.error_c2Mc1.rotation_rad * kDegPerRad << " deg / " << r.error_c2Mc1.translation_m * 1e3 << " mm";
  s.calibration_note = note.str();
  s.calibration = std::move(r);
  s.calibration_to_run.reset();
}

Scenario loadCalibratedScenario(const std::string& file) {
  Scenario s = loadScenario(file);
  runScenarioCalibration(s);
  return s;
}

}  // namespace asv
