// SPDX-License-Identifier: GPL-2.0-or-later
#include "servo/simulation.h"

#include <chrono>
#include <future>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "camera/camera_io.h"
#include "geometry/error.h"
#include "io/indexed_files.h"
#include "io/yaml_fields.h"
#include "robot/robot_io.h"
#include "servo/rig_calibration.h"
#include "stereo/rig_io.h"
#include "stereo/target_pose_stereo.h"
#include "vision/detector.h"
#include "vision/target_pose.h"

namespace asv {
namespace {
constexpr double kDeg = M_PI / 180.0;


Pose perturb(const Pose& p, double rotation_deg, double translation_mm, double sign) {
  // A deterministic calibration error: rotation about a fixed oblique axis, translation along another.
  const Quaternion dq = Quaternion::fromAxisAngle(Eigen::Vector3d(1, 2, 3), sign * rotation_deg * kDeg);
  return {(p.q * dq).normalized(), p.t + sign * translation_mm * 1e-3 * Eigen::Vector3d(2, -1, 1).normalized()};
}
}  // namespace

Scenario loadScenario(const std::string& file, bool calibrate) {
  const io::Field root = io::Field::load(file);
  const ScrewChain robot = loadRobot(io::resolveRelative(file, root["robot"].text()));
  Scenario s(robot);
  s.name = root.has("name") ? root["name"].text() : file;
  s.camera1 = readCamera(io::resolveRelative(file, root["camera1"].text()));
  s.camera2 = readCamera(io::resolveRelative(file, root["camera2"].text()));
  s.eMc1_true = root["eMc1"].pose();
  s.eMc2_true = root["eMc2"].pose();
  s.eMc1 = s.eMc1_true;
  s.eMc2 = s.eMc2_true;
  if (root.has("calibration_error") && root.has("calibration")) {
    root["calibration"].fail("either 'calibration' or 'calibration_error', not both");
  }
  if (root.has("calibration_error")) {
    const io::Field e = root["calibration_error"];
    const double r = e["rotation_deg"].number(0, 10), t = e["translation_mm"].number(0, 100);
    s.eMc1 = perturb(s.eMc1_true, r, t, 1.0);
    s.eMc2 = perturb(s.eMc2_true, r, t, -1.0);
    s.calibration_note = "the true rig perturbed by " + e["rotation_deg"].text() + " deg / " + e["translation_mm"].text() + " mm";
  }
  const io::Field tag = root["tag"];
  s.tag_id = static_cast<int>(tag["id"].number(0, 586));
  s.tag_size_m = tag["size_m"].number(1e-3, 2.0);
  s.rMo = tag["rMo"].pose();
  s.q0 = root["initial_joints_deg"].vector(robot.dof()) * kDeg;
  if (!robot.positionLimitViolations(s.q0).empty()) root["initial_joints_deg"].fail("joint angles within the robot's limits");
  s.cdMo = root["cdMo"].pose();
  if (!(s.cdMo.t.z() > 0)) root["cdMo"].fail("a desired pose with the tag in front of camera 1 (t_z > 0)");
  s.dt_s = 1.0 / root["camera_rate_hz"].number(1, 1000);
  s.max_steps = static_cast<int>(root["max_steps"].number(1, 1e6));
  if (root.has("supersample")) s.render.supersample = static_cast<int>(root["supersample"].number(1, 4));
  if (root.has("noise_sigma")) s.render.noise_sigma = root["noise_sigma"].number(0, 50);
  if (root.has("detector_decimate")) s.detector_decimate = root["detector_decimate"].number(1, 4);
  if (root.has("detector_quad_sigma")) s.detector_quad_sigma = root["detector_quad_sigma"].number(0, 10);
  if (root.has("occlusion_steps")) {
    const Eigen::VectorXd w = root["occlusion_steps"].vector(2);
    if (!(w[0] >= 0 && w[1] >= w[0])) root["occlusion_steps"].fail("[start, end) with 0 <= start <= end");
    s.occlusion_start = static_cast<int>(w[0]);
    s.occlusion_end = static_cast<int>(w[1]);
  }
  if (root.has("calibration")) {
    const io::Field c = root["calibration"];
    if (c.has("rig")) {
      const std::string rig_file = io::resolveRelative(file, c["rig"].text());
      const RigFile rig = loadRig(rig_file);
      if (!rig.eMc1 || !rig.eMc2) c["rig"].fail("a rig file with eMc1 and eMc2 (asv calibrate-sim --output-rig writes one)");
      s.eMc1 = *rig.eMc1;
      s.eMc2 = *rig.eMc2;
      s.calibration_note = "from the rig file " + rig_file;
    } else if (!calibrate) {
      s.calibration_note = "not run (this component uses the true rig only)";
    } else {
      RigCalibrationOptions o;
      if (c.has("target")) {
        o.grid = parseTargetSpec(c["target"].text());
        if (o.grid.kind != TargetSpec::Kind::AprilGrid) c["target"].fail("an AprilGrid (aprilgrid:COLSxROWS:TAG_M:SPACING or aprilgrid:FILE.yaml)");
      }
      if (c.has("views")) o.views = static_cast<int>(c["views"].number(3, 1000));
      if (c.has("seed")) o.seed = static_cast<std::uint64_t>(c["seed"].number(0, 1e15));
      if (c.has("noise_sigma")) o.render.noise_sigma = c["noise_sigma"].number(0, 50);
      o.render.seed = o.seed;
      s.calibration = std::make_shared<const RigCalibrationResult>(calibrateRigInSimulation(s, o));
      s.eMc1 = s.calibration->eMc1;
      s.eMc2 = s.calibration->eMc2;
      std::ostringstream note;
      note.precision(3);
      note << "asv's simulated calibration run (" << s.calibration->views_used << " AprilGrid views, image noise " << o.render.noise_sigma
           << " gray levels): eMc1 off by " << s.calibration->error_eMc1.rotation_rad * 180 / M_PI << " deg / "
           << s.calibration->error_eMc1.translation_m * 1e3 << " mm, c2Mc1 by " << s.calibration->error_c2Mc1.rotation_rad * 180 / M_PI
           << " deg / " << s.calibration->error_c2Mc1.translation_m * 1e3 << " mm";
      s.calibration_note = note.str();
    }
  }
  return s;
}

SceneSpec Scenario::scene() const {
  SceneSpec s;
  s.camera1 = camera1;
  s.camera2 = camera2;
  s.eMc1_true = eMc1_true;
  s.eMc2_true = eMc2_true;
  s.tag_id = tag_id;
  s.tag_size_m = tag_size_m;
  s.rMo = rMo;
  s.render = render;
  s.detector_decimate = detector_decimate;
  s.detector_quad_sigma = detector_quad_sigma;
  return s;
}

SimulationResult runSimulation(const Scenario& sc, const std::function<void(int, int)>& progress, SimulationObserver* observer) {
  const auto wall0 = std::chrono::steady_clock::now();
  SimulatedArm arm(sc.robot, sc.q0);
  StereoCameraSim cameras(sc.scene());
  const StereoPoseEstimator estimator(sc.camera1, sc.camera2, sc.eMc1, sc.eMc2, sc.tag_id, sc.tag_size_m);
  ServoController controller(sc.robot, sc.eMc1, sc.cdMo, sc.pbvs, sc.converged_translation_mm, sc.converged_rotation_deg);

  SimulationResult out;
  for (int step = 0; step < sc.max_steps; ++step) {
    const auto utime = static_cast<std::int64_t>(std::llround(step * sc.dt_s * 1e6));
    StepLog log;
    log.time_s = step * sc.dt_s;
    log.q = arm.q();
    if (observer) observer->jointState(utime, step, arm.q(), arm.qdot());
    const Pose rMe = arm.rMe();
    log.camera_position_m = (rMe * sc.eMc1_true).t;
    const bool occluded = step >= sc.occlusion_start && step < sc.occlusion_end;
    const StereoCameraSim::Frame frame = cameras.capture(rMe, step, occluded);
    cameras.reacquire(frame);
    if (step == 0) {
      out.first1 = frame.image1;
      out.first2 = frame.image2;
    }
    out.last1 = frame.image1;
    out.last2 = frame.image2;
    if (observer) {
      observer->frame(utime, frame);
      observer->features(utime, frame.features1);
      observer->features(utime, frame.features2);
    }
    const TargetEstimate estimate = estimator.estimate(&frame.features1, &frame.features2);
    if (observer) observer->targetPose(utime, step, estimate);
    const auto seen = [&](const CameraFeatures& f) {
      for (const TagDetection& d : f.detections) {
        if (d.id == sc.tag_id) return 1;
      }
      return 0;
    };
    log.tags_seen = seen(frame.features1) + seen(frame.features2);
    const PoseDistance true_err = distance(sc.cdMo * frame.c1Mo_true.inverse(), Pose());
    log.true_translation_mm = true_err.translation_m * 1e3;
    log.true_rotation_deg = true_err.rotation_rad / kDeg;

    const ServoController::Output control = controller.step(estimate, arm.q(), sc.dt_s);
    log.state = control.state;
    log.v_c = control.v_c;
    log.qdot = control.qdot;
    log.estimated_translation_mm = control.estimated_translation_mm;
    log.estimated_rotation_deg = control.estimated_rotation_deg;
    if (observer) {
      observer->command(utime, step, utime, control.qdot);
      observer->status(utime, step, control, controller.iterations());
    }
    if (control.converged) {
      out.log.push_back(log);
      out.converged = true;
      break;
    }
    arm.command(control.qdot);
    for (Eigen::Index i = 0; i < arm.qdot().size(); ++i) {
      out.max_joint_velocity_deg_s = std::max(out.max_joint_velocity_deg_s, std::abs(arm.qdot()[i]) / kDeg);
    }
    arm.step(sc.dt_s);
    out.log.push_back(log);
    if (progress) progress(step + 1, sc.max_steps);
  }
  out.iterations = static_cast<int>(out.log.size());
  out.sim_time_s = out.iterations * sc.dt_s;
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace asv
