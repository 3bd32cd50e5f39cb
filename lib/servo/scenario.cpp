// SPDX-License-Identifier: GPL-2.0-or-later
#include "servo/scenario.h"

#include <cmath>

#include "camera/camera_io.h"
#include "geometry/error.h"
#include "geometry/units.h"
#include "io/indexed_files.h"
#include "io/yaml_fields.h"
#include "robot/robot_io.h"
#include "stereo/rig_io.h"

namespace asv {
namespace {

Pose perturb(const Pose& p, double rotation_deg, double translation_mm, double sign) {
  // A deterministic calibration error: rotation about a fixed oblique axis, translation along another.
  const Quaternion dq = Quaternion::fromAxisAngle(Eigen::Vector3d(1, 2, 3), sign * rotation_deg * kRadPerDeg);
  return {(p.q * dq).normalized(), p.t + sign * translation_mm * 1e-3 * Eigen::Vector3d(2, -1, 1).normalized()};
}

void requireCalibrated(const Scenario& s, const char* who) {
  if (s.calibration_to_run) {
    throw InputError(s.name + ": " + who + " needs the calibrated rig, and the scenario's calibration has not been run "
                     "(runScenarioCalibration, or loadCalibratedScenario)");
  }
}
}  // namespace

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
  s.q0 = root["initial_joints_deg"].vector(robot.dof()) * kRadPerDeg;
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
      s.calibration_to_run = o;
      s.calibration_note = "the simulated calibration run, not run yet";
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

StereoPoseEstimator Scenario::makeEstimator() const {
  requireCalibrated(*this, "the stereo pose estimator");
  return StereoPoseEstimator(camera1, camera2, eMc1, eMc2, tag_id, tag_size_m);
}

ServoController Scenario::makeController() const {
  requireCalibrated(*this, "the servo controller");
  return ServoController(robot, eMc1, cdMo, pbvs, converged_translation_mm, converged_rotation_deg);
}

}  // namespace asv
