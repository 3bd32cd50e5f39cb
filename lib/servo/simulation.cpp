// SPDX-License-Identifier: GPL-2.0-or-later
#include "servo/simulation.h"

#include <chrono>
#include <future>
#include <cmath>
#include <filesystem>

#include "camera/camera_io.h"
#include "geometry/error.h"
#include "io/indexed_files.h"
#include "io/yaml_fields.h"
#include "robot/robot_io.h"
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

const char* toString(ServoState s) {
  switch (s) {
    case ServoState::Servoing: return "SERVOING";
    case ServoState::OneCamera: return "ONE_CAMERA";
    case ServoState::TargetLost: return "TARGET_LOST";
    case ServoState::Recovered: return "RECOVERED";
  }
  return "?";
}

Scenario loadScenario(const std::string& file) {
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
  if (root.has("calibration_error")) {
    const io::Field e = root["calibration_error"];
    const double r = e["rotation_deg"].number(0, 10), t = e["translation_mm"].number(0, 100);
    s.eMc1 = perturb(s.eMc1_true, r, t, 1.0);
    s.eMc2 = perturb(s.eMc2_true, r, t, -1.0);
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
  if (root.has("occlusion_steps")) {
    const Eigen::VectorXd w = root["occlusion_steps"].vector(2);
    if (!(w[0] >= 0 && w[1] >= w[0])) root["occlusion_steps"].fail("[start, end) with 0 <= start <= end");
    s.occlusion_start = static_cast<int>(w[0]);
    s.occlusion_end = static_cast<int>(w[1]);
  }
  return s;
}

SimulationResult runSimulation(const Scenario& sc, const std::function<void(int, int)>& progress) {
  const auto wall0 = std::chrono::steady_clock::now();
  TargetSpec spec;
  spec.kind = TargetSpec::Kind::AprilTag;
  spec.family = "36h11";
  spec.tag_size_m = sc.tag_size_m;
  const TagRenderer renderer(spec, sc.tag_id);
  AprilTagDetector detector1(spec, true, sc.detector_decimate), detector2(spec, true, sc.detector_decimate);
  const StereoRig rig_calibrated(sc.camera1, sc.camera2, sc.eMc2.inverse() * sc.eMc1);
  const Pose c1Mc2_cal = sc.eMc1.inverse() * sc.eMc2;
  PbvsController controller(sc.robot, sc.eMc1, sc.cdMo, sc.pbvs);
  const vpCameraParameters vcam1 = sc.camera1.toVisp(), vcam2 = sc.camera2.toVisp();

  SimulationResult out;
  Eigen::VectorXd q = sc.q0;
  bool was_lost = false;
  for (int step = 0; step < sc.max_steps; ++step) {
    StepLog log;
    log.time_s = step * sc.dt_s;
    log.q = q;
    const Pose rMe = sc.robot.forwardKinematics(q);
    const Pose c1Mo_true = (rMe * sc.eMc1_true).inverse() * sc.rMo;
    const Pose c2Mo_true = (rMe * sc.eMc2_true).inverse() * sc.rMo;
    log.camera_position_m = (rMe * sc.eMc1_true).t;
    const bool occluded = step >= sc.occlusion_start && step < sc.occlusion_end;
    const auto find = [&](AprilTagDetector& d, const vpImage<unsigned char>& I) {
      if (occluded) return std::optional<TagDetection>();
      for (const TagDetection& t : d.detect(I)) {
        if (t.id == sc.tag_id) return std::optional<TagDetection>(t);
      }
      return std::optional<TagDetection>();
    };
    // The two cameras are independent: render and detect them on both cores.
    RenderOptions ro1 = sc.render, ro2 = sc.render;
    ro1.seed = sc.render.seed + static_cast<std::uint64_t>(step) * 2;
    ro2.seed = ro1.seed + 1;
    vpImage<unsigned char> I1, I2;
    std::optional<TagDetection> d1, d2;
    auto second = std::async(std::launch::async, [&] {
      I2 = renderer.render(sc.camera2, c2Mo_true, ro2);
      d2 = find(detector2, I2);
    });
    I1 = renderer.render(sc.camera1, c1Mo_true, ro1);
    d1 = find(detector1, I1);
    second.get();
    if (step == 0) {
      out.first1 = I1;
      out.first2 = I2;
    }
    out.last1 = I1;
    out.last2 = I2;
    log.tags_seen = int(d1.has_value()) + int(d2.has_value());
    std::optional<Pose> c1Mo_est;
    try {
      if (d1 && d2) {
        c1Mo_est = stereoTargetPose(rig_calibrated, d1->object, d1->corners, d2->corners).c1Mo;
      } else if (d1) {
        c1Mo_est = estimateTargetPose(d1->object, d1->corners, vcam1).cMo;
      } else if (d2) {
        c1Mo_est = c1Mc2_cal * estimateTargetPose(d2->object, d2->corners, vcam2).cMo;
      }
    } catch (const Error&) {
      c1Mo_est.reset();  // a degenerate measurement is treated as no measurement
    }
    const PoseDistance true_err = distance(sc.cdMo * c1Mo_true.inverse(), Pose());
    log.true_translation_mm = true_err.translation_m * 1e3;
    log.true_rotation_deg = true_err.rotation_rad / kDeg;
    if (!c1Mo_est) {
      log.state = ServoState::TargetLost;
      log.qdot = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(sc.robot.dof()));  // zero velocity, never a jump
      was_lost = true;
    } else {
      log.state = log.tags_seen == 2 ? (was_lost ? ServoState::Recovered : ServoState::Servoing) : ServoState::OneCamera;
      if (log.tags_seen == 2) was_lost = false;
      const PoseDistance est = distance(controller.error(*c1Mo_est), Pose());
      log.estimated_translation_mm = est.translation_m * 1e3;
      log.estimated_rotation_deg = est.rotation_rad / kDeg;
      if (log.estimated_translation_mm < sc.converged_translation_mm &&
          log.estimated_rotation_deg < sc.converged_rotation_deg) {
        log.qdot = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(sc.robot.dof()));
        out.log.push_back(log);
        out.converged = true;
        break;
      }
      log.v_c = controller.cameraVelocity(*c1Mo_est);
      log.qdot = controller.jointVelocities(q, log.v_c, sc.dt_s);
    }
    for (Eigen::Index i = 0; i < log.qdot.size(); ++i) {
      out.max_joint_velocity_deg_s = std::max(out.max_joint_velocity_deg_s, std::abs(log.qdot[i]) / kDeg);
    }
    q += log.qdot * sc.dt_s;
    out.log.push_back(log);
    if (progress) progress(step + 1, sc.max_steps);
  }
  out.iterations = static_cast<int>(out.log.size());
  out.sim_time_s = out.iterations * sc.dt_s;
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace asv
