// SPDX-License-Identifier: GPL-2.0-or-later
#include "sim/scenario.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "camera/camera_io.h"
#include "geometry/error.h"
#include "geometry/units.h"
#include "io/indexed_files.h"
#include "io/yaml_fields.h"
#include "robot/inverse_kinematics.h"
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
LoopTiming readTiming(const io::Field& f) {
  f.allowOnly({"control_rate_hz", "exposure_ms", "processing_ms", "command_delay_ms"});
  LoopTiming t;
  if (f.has("control_rate_hz")) t.control_rate_hz = f["control_rate_hz"].number(1, 1e5);
  if (f.has("exposure_ms")) t.exposure_s = f["exposure_ms"].number(0, 1000) * 1e-3;
  if (f.has("processing_ms")) t.processing_s = f["processing_ms"].number(0, 10000) * 1e-3;
  if (f.has("command_delay_ms")) t.command_delay_s = f["command_delay_ms"].number(0, 1000) * 1e-3;
  return t;
}

void readTracking(const io::Field& f, TrackingOptions& o) {
  f.allowOnly({"acceleration_sigma_m_s2", "angular_acceleration_sigma_deg_s2", "stereo_lateral_mm", "stereo_depth_mm", "stereo_rotation_deg",
               "mono_lateral_mm", "mono_depth_mm", "mono_rotation_deg", "feedforward", "feedforward_decay_s", "max_speed_unseen_m_s",
               "max_position_sigma_mm"});
  const auto num = [&](const char* key, double& v, double lo, double hi) {
    if (f.has(key)) v = f[key].number(lo, hi);
  };
  num("acceleration_sigma_m_s2", o.filter.acceleration_sigma_m_s2, 1e-6, 1e3);
  double ang_deg = o.filter.angular_acceleration_sigma_rad_s2 * kDegPerRad;
  num("angular_acceleration_sigma_deg_s2", ang_deg, 1e-6, 1e5);
  o.filter.angular_acceleration_sigma_rad_s2 = ang_deg * kRadPerDeg;
  num("stereo_lateral_mm", o.stereo_lateral_mm, 1e-6, 1e3);
  num("stereo_depth_mm", o.stereo_depth_mm, 1e-6, 1e3);
  num("stereo_rotation_deg", o.stereo_rotation_deg, 1e-6, 90);
  num("mono_lateral_mm", o.mono_lateral_mm, 1e-6, 1e3);
  num("mono_depth_mm", o.mono_depth_mm, 1e-6, 1e3);
  num("mono_rotation_deg", o.mono_rotation_deg, 1e-6, 90);
  num("feedforward_decay_s", o.feedforward_decay_s, 1e-3, 1e3);
  num("max_speed_unseen_m_s", o.max_speed_unseen_m_s, 1e-6, 10);
  num("max_position_sigma_mm", o.max_position_sigma_mm, 1e-3, 1e4);
  if (f.has("feedforward")) o.feedforward = f["feedforward"].boolean();
}
}  // namespace

const char* toString(ControllerKind k) { return k == ControllerKind::Pbvs ? "pbvs" : "tracking"; }
const char* toString(CameraMode m) { return m == CameraMode::Stereo ? "stereo" : "mono"; }

LoopTiming movingTargetTiming() {
  LoopTiming t;
  t.control_rate_hz = 1000;
  t.exposure_s = 4e-3;
  t.processing_s = 15e-3;
  t.command_delay_s = 1e-3;
  return t;
}

int Scenario::frames() const {
  if (duration_s > 0) return std::max(1, static_cast<int>(std::ceil(duration_s / dt_s - 1e-9)));
  return max_steps;
}

void checkReach(const Scenario& s) {
  if (!s.moving()) return;
  const double end = s.duration_s > 0 ? s.duration_s : s.max_steps * s.dt_s;
  // A periodic motion repeats after one period from its start: checking beyond adds nothing.
  double span = end;
  const TargetMotion& m = s.target_motion;
  if (m.type == TargetMotion::Type::Circle) span = std::min(end, m.start_s + m.period_s);
  if (m.type == TargetMotion::Type::Linear && m.velocity_m_s.norm() == 0) span = std::min(end, m.start_s + 2 * M_PI / m.angular_velocity_rad_s.norm());
  Eigen::VectorXd q = s.q0, next;
  const Pose c1Md = s.cdMo.inverse(), c1Me = s.eMc1_true.inverse();
  const double step = std::max(0.1, span / 500);  // at most 500 solutions: a long run is checked more coarsely
  const long samples = static_cast<long>(std::floor(span / step + 1e-9));
  for (long i = 0; i <= samples; ++i) {
    const double t = static_cast<double>(i) * step;
    const Pose rMe = s.rMoAt(t) * c1Md * c1Me;
    if (!inverseKinematics(s.robot, rMe, q, next)) {
      std::ostringstream msg;
      msg << s.name << ": target_motion: at simulated time t = " << std::fixed << std::setprecision(1) << t
          << " s the desired camera pose (cdMo relative to the moving tag) is out of the arm's reach (no inverse kinematics solution "
             "within the joint limits); shorten duration_s or the motion";
      throw InputError(msg.str());
    }
    q = next;
  }
}

namespace {
/// The `render:` block: the image's options and the realistic scene (docs/scene.md).
void readRender(const std::string& file, const io::Field& root, Scenario& s) {
  const io::Field r = root["render"];
  r.allowOnly({"supersample", "noise_sigma", "blur_sigma_px", "detector_decimate", "detector_quad_sigma", "scene", "sparse_regions", "survey_period"});
  for (const char* key : {"supersample", "noise_sigma", "detector_decimate", "detector_quad_sigma"}) {
    if (r.has(key) && root.has(key)) r[key].fail(std::string("either render.") + key + " or the top-level " + key + ", not both");
  }
  if (r.has("supersample")) s.render.supersample = static_cast<int>(r["supersample"].number(1, 4));
  if (r.has("noise_sigma")) s.render.noise_sigma = r["noise_sigma"].number(0, 50);
  if (r.has("blur_sigma_px")) s.render.blur_sigma_px = r["blur_sigma_px"].number(0, 20);
  if (r.has("detector_decimate")) s.detector_decimate = r["detector_decimate"].number(1, 4);
  if (r.has("detector_quad_sigma")) s.detector_quad_sigma = r["detector_quad_sigma"].number(0, 10);
  if (r.has("sparse_regions")) s.sparse_regions = r["sparse_regions"].boolean();
  if (r.has("survey_period")) {
    const double n = r["survey_period"].number(1, 1e6);
    if (n != std::floor(n)) r["survey_period"].fail("a whole number of frames >= 1");
    s.survey_period = static_cast<int>(n);
  }
  if (!r.has("scene")) return;
  // The scene inline, or in a file of its own (paths in it relative to that file).
  std::string scene_file = file;
  std::optional<io::Field> loaded;
  if (r["scene"].node().IsScalar()) {
    scene_file = io::resolveRelative(file, r["scene"].text());
    loaded.emplace(io::Field::load(scene_file));
  }
  const io::Field sc = loaded ? *loaded : r["scene"];
  sc.allowOnly({"photos", "mosaic_cols", "texel_mm", "mosaic_offset_mm", "background_gray", "gradient_per_m", "gradient_direction_deg",
                "vignetting", "exposure_amplitude", "exposure_period_s", "distractors"});
  SceneOptions& o = s.scene_options;
  if (sc.has("photos")) {
    const io::Field list = sc["photos"];
    for (std::size_t i = 0; i < list.size(); ++i) s.scene_photo_files.push_back(io::resolveRelative(scene_file, list[i].text()));
    try {
      o.photos = loadScenePhotos(s.scene_photo_files);
    } catch (const InputError& e) {
      list.fail(std::string("readable 8-bit photographs (") + e.what() + ")");
    }
  }
  if (sc.has("mosaic_cols")) o.mosaic_cols = static_cast<int>(sc["mosaic_cols"].number(1, 64));
  if (sc.has("texel_mm")) o.texel_m = sc["texel_mm"].number(1e-3, 100) * 1e-3;
  if (sc.has("mosaic_offset_mm")) o.mosaic_offset_m = sc["mosaic_offset_mm"].vector(2) * 1e-3;
  if (sc.has("background_gray")) o.background_gray = static_cast<unsigned char>(sc["background_gray"].number(0, 255));
  if (sc.has("gradient_per_m")) o.gradient_per_m = sc["gradient_per_m"].number(-100, 100);
  if (sc.has("gradient_direction_deg")) o.gradient_direction_rad = sc["gradient_direction_deg"].number(-360, 360) * kRadPerDeg;
  if (sc.has("vignetting")) o.vignetting = sc["vignetting"].number(0, 1);
  if (sc.has("exposure_amplitude")) o.exposure_amplitude = sc["exposure_amplitude"].number(0, 0.99);
  if (sc.has("exposure_period_s")) o.exposure_period_s = sc["exposure_period_s"].number(1e-3, 1e5);
  if (sc.has("distractors")) {
    const io::Field list = sc["distractors"];
    for (std::size_t i = 0; i < list.size(); ++i) {
      const io::Field d = list[i];
      d.allowOnly({"id", "size_m", "centre_mm", "yaw_deg"});
      SceneTag t;
      t.id = static_cast<int>(d["id"].number(0, 586));
      t.size_m = d["size_m"].number(1e-3, 2.0);
      t.centre_m = d["centre_mm"].vector(2) * 1e-3;
      if (d.has("yaw_deg")) t.yaw_rad = d["yaw_deg"].number(-360, 360) * kRadPerDeg;
      // A distractor over the target would hide it: the two outer squares (white border, 10/8 of
      // the black square) must not overlap.
      const double reach = 0.5 * 1.25 * (t.size_m + s.tag_size_m) * std::sqrt(2.0);
      if (t.centre_m.norm() < reach) d["centre_mm"].fail("a place where the distractor does not cover the target (its centre at least " +
                                                          std::to_string(static_cast<int>(std::ceil(reach * 1e3))) + " mm from the target's)");
      o.distractors.push_back(t);
    }
  }
  checkSceneOptions(o);
  s.realistic = true;
}
/// `cameraN_joints:` of a scenario: up to two revolute joints per camera, in {E} at the zero pose.
void readCameraJoints(const io::Field& f, int camera, const Scenario& s, ActiveCameras& active) {
  if (f.size() < 1 || f.size() > 2) f.fail("1 or 2 joints (pan, then tilt)");
  std::vector<ScrewJoint> joints;
  Eigen::VectorXd offset(static_cast<Eigen::Index>(f.size())), noise(offset.size()), theta0(offset.size()), believed_offset(offset.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    const io::Field j = f[i];
    j.allowOnly({"axis_in_E", "point_in_E_mm", "limits_deg", "max_velocity_deg_s", "zero_offset_deg", "encoder_noise_deg", "initial_deg",
                 "believed_zero_offset_deg"});
    ScrewJoint sj;
    sj.name = "camera" + std::to_string(camera) + "_joint" + std::to_string(i + 1);
    sj.axis = j["axis_in_E"].vector3();
    if (!(sj.axis.norm() > 1e-9)) j["axis_in_E"].fail("a nonzero direction");
    sj.point = j["point_in_E_mm"].vector3() * 1e-3;
    const Eigen::VectorXd lim = j["limits_deg"].vector(2);
    if (!(lim[0] < lim[1]) || lim[0] < -180 || lim[1] > 180) j["limits_deg"].fail("[min, max] in deg with -180 <= min < max <= 180");
    sj.limits.position_min = lim[0] * kRadPerDeg;
    sj.limits.position_max = lim[1] * kRadPerDeg;
    sj.limits.velocity_max = j["max_velocity_deg_s"].number(1e-3, 3600) * kRadPerDeg;
    const auto e = static_cast<Eigen::Index>(i);
    offset[e] = j.has("zero_offset_deg") ? j["zero_offset_deg"].number(-10, 10) * kRadPerDeg : 0.0;
    noise[e] = j.has("encoder_noise_deg") ? j["encoder_noise_deg"].number(0, 5) * kRadPerDeg : 0.0;
    believed_offset[e] = j.has("believed_zero_offset_deg") ? j["believed_zero_offset_deg"].number(-10, 10) * kRadPerDeg : 0.0;
    theta0[e] = j.has("initial_deg") ? j["initial_deg"].number(lim[0], lim[1]) * kRadPerDeg : std::clamp(0.0, sj.limits.position_min, sj.limits.position_max);
    joints.push_back(sj);
  }
  ActiveCameras& a = active;
  const int k = camera - 1;
  a.model_joints[k] = joints;
  a.encoders[k].zero_offset_rad = offset;
  a.encoders[k].noise_sigma_rad = noise;
  a.model_zero_offset_rad[k] = believed_offset;
  a.theta0[k] = theta0;
  (camera == 1 ? a.true1 : a.true2) = CameraMount(camera == 1 ? s.eMc1_true : s.eMc2_true, joints);
}

void readActive(const io::Field& root, Scenario& s) {
  auto active = std::make_shared<ActiveCameras>();
  ActiveCameras& a = *active;
  a.true1 = CameraMount(s.eMc1_true);
  a.true2 = CameraMount(s.eMc2_true);
  for (int k = 0; k < 2; ++k) {
    a.model_zero_offset_rad[k] = a.encoders[k].zero_offset_rad = a.encoders[k].noise_sigma_rad = a.theta0[k] = Eigen::VectorXd();
  }
  if (root.has("camera1_joints")) readCameraJoints(root["camera1_joints"], 1, s, a);
  if (root.has("camera2_joints")) readCameraJoints(root["camera2_joints"], 2, s, a);
  // The hand's goal: given, or the fixed rig's (camera 1 at cdMo with its joints at zero), so that
  // the hand ends where it would with the cameras bolted on.
  if (root.has("eMo_desired")) {
    a.eMo_desired = root["eMo_desired"].pose();
    s.cdMo = s.eMc1_true.inverse() * a.eMo_desired;  // the reach check's camera-1 goal at zero joints
  } else {
    a.eMo_desired = s.eMc1_true * s.cdMo;
  }
  if (root.has("gaze")) {
    const io::Field g = root["gaze"];
    g.allowOnly({"enabled", "gain_per_s", "feedforward", "seed"});
    const auto flag = [&](const char* key, bool& v) {
      if (g.has(key)) v = g[key].boolean();
    };
    flag("enabled", a.gaze_enabled);
    flag("feedforward", a.gaze.feedforward);
    if (g.has("gain_per_s")) a.gaze.gain_per_s = g["gain_per_s"].number(1e-3, 1e3);
    if (g.has("seed")) a.seed = static_cast<std::uint64_t>(g["seed"].number(0, 1e15));
  }
  s.active = std::move(active);
}

/// calibration_error: the calibrated rig is the true one perturbed (and not beside 'calibration').
void readCalibrationError(const io::Field& root, Scenario& s) {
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
}

/// occlusion_steps or occlusion_s: the frames in which the tag is hidden.
void readOcclusion(const io::Field& root, Scenario& s) {
  if (root.has("occlusion_steps")) {
    const Eigen::VectorXd w = root["occlusion_steps"].vector(2);
    if (!(w[0] >= 0 && w[1] >= w[0])) root["occlusion_steps"].fail("[start, end) with 0 <= start <= end");
    s.occlusion_start = static_cast<int>(w[0]);
    s.occlusion_end = static_cast<int>(w[1]);
  }
  if (root.has("occlusion_s")) {
    if (root.has("occlusion_steps")) root["occlusion_s"].fail("either occlusion_steps or occlusion_s, not both");
    const Eigen::VectorXd w = root["occlusion_s"].vector(2);
    if (!(w[0] >= 0 && w[1] >= w[0])) root["occlusion_s"].fail("[start, end) in s with 0 <= start <= end");
    // Frames whose exposure starts inside the window.
    s.occlusion_start = static_cast<int>(std::ceil(w[0] / s.dt_s - 1e-9));
    s.occlusion_end = static_cast<int>(std::ceil(w[1] / s.dt_s - 1e-9));
  }
}

/// controller (pbvs | tracking) and cameras (stereo | mono).
void readModes(const io::Field& root, Scenario& s) {
  if (root.has("controller")) {
    const std::string v = root["controller"].text();
    if (v != "pbvs" && v != "tracking") root["controller"].fail("pbvs or tracking");
    s.controller = v == "pbvs" ? ControllerKind::Pbvs : ControllerKind::Tracking;
  }
  if (root.has("cameras")) {
    const std::string v = root["cameras"].text();
    if (v != "stereo" && v != "mono") root["cameras"].fail("stereo or mono");
    s.cameras = v == "mono" ? CameraMode::Mono : CameraMode::Stereo;
  }
}

/// calibration: a rig file, or the simulated calibration run to do before the loop.
void readCalibration(const std::string& file, const io::Field& c, Scenario& s) {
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

}  // namespace

Scenario loadScenario(const std::string& file, double duration_s) {
  const io::Field root = io::Field::load(file);
  root.allowOnly({"name", "robot", "camera1", "camera2", "eMc1", "eMc2", "calibration", "calibration_error", "tag", "initial_joints_deg", "cdMo",
                  "camera_rate_hz", "max_steps", "supersample", "noise_sigma", "detector_decimate", "detector_quad_sigma", "occlusion_steps",
                  "occlusion_s", "target_motion", "duration_s", "tracking_settle_s", "tracking_tolerance_mm", "tracking_tolerance_deg", "timing",
                  "motion_blur", "controller", "cameras", "tracking", "render", "camera1_joints", "camera2_joints", "eMo_desired", "gaze", "command_shaping"});
  const ScrewChain robot = loadRobot(io::resolveRelative(file, root["robot"].text()));
  Scenario s(robot);
  s.name = root.has("name") ? root["name"].text() : file;
  if (root.has("command_shaping")) s.command_shaping = root["command_shaping"].boolean();
  s.camera1 = readCamera(io::resolveRelative(file, root["camera1"].text()));
  s.camera2 = readCamera(io::resolveRelative(file, root["camera2"].text()));
  s.eMc1_true = root["eMc1"].pose();
  s.eMc2_true = root["eMc2"].pose();
  s.eMc1 = s.eMc1_true;
  s.eMc2 = s.eMc2_true;
  readCalibrationError(root, s);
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
  if (root.has("render")) readRender(file, root, s);
  readOcclusion(root, s);
  if (root.has("target_motion")) s.target_motion = readTargetMotion(root["target_motion"]);
  if (root.has("duration_s")) s.duration_s = root["duration_s"].number(1e-3, 1e5);
  if (s.moving() && s.duration_s == 0) root["target_motion"].fail("a duration_s beside a moving target (it runs that long, without stopping at convergence)");
  if (root.has("tracking_settle_s")) s.tracking_settle_s = root["tracking_settle_s"].number(0, 1e5);
  if (root.has("tracking_tolerance_mm")) s.tracking_tolerance_mm = root["tracking_tolerance_mm"].number(1e-3, 1e4);
  if (root.has("tracking_tolerance_deg")) s.tracking_tolerance_deg = root["tracking_tolerance_deg"].number(1e-3, 180);
  if (s.moving()) s.timing = movingTargetTiming();
  if (root.has("timing")) s.timing = readTiming(root["timing"]);
  if (s.timing.control_rate_hz > 0 && s.timing.control_rate_hz < 1.0 / s.dt_s - 1e-9) root["timing"]["control_rate_hz"].fail("a control rate at least the camera rate");
  if (s.timing.exposure_s >= s.dt_s) root["timing"]["exposure_ms"].fail("an exposure shorter than the camera period");
  if (root.has("motion_blur")) s.motion_blur = root["motion_blur"].boolean();
  readModes(root, s);
  if (root.has("tracking")) readTracking(root["tracking"], s.tracking);
  if (root.has("camera1_joints") || root.has("camera2_joints")) {
    readActive(root, s);
  } else {
    for (const char* key : {"eMo_desired", "gaze"}) {
      if (root.has(key)) root[key].fail("camera1_joints or camera2_joints beside it (it belongs to active cameras)");
    }
  }
  if (duration_s != 0) {
    if (!(duration_s > 0) || !std::isfinite(duration_s)) throw InputError(file + ": a run's duration must be finite and > 0 s, got " + std::to_string(duration_s));
    s.duration_s = duration_s;  // the caller's, in place of the file's: the reach is checked once, for it
  }
  try {
    checkReach(s);
  } catch (const InputError& e) {
    throw InputError(file + ": " + e.what());
  }
  if (root.has("calibration")) readCalibration(file, root["calibration"], s);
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
  s.realistic = realistic;
  s.sparse_regions = sparse_regions;
  s.survey_period = survey_period;
  s.scene = scene_options;
  s.frame_period_s = dt_s;
  return s;
}

StereoPoseEstimator Scenario::makeEstimator() const {
  requireCalibrated(*this, "the stereo pose estimator");
  return StereoPoseEstimator(camera1, camera2, eMc1, eMc2, tag_id, tag_size_m);
}

TrackingController Scenario::makeTrackingController() const {
  requireCalibrated(*this, "the tracking controller");
  if (active) return TrackingController(robot, Pose(), active->eMo_desired, pbvs, tracking, converged_translation_mm, converged_rotation_deg);
  return TrackingController(robot, eMc1, cdMo, pbvs, tracking, converged_translation_mm, converged_rotation_deg);
}

ServoController Scenario::makeController() const {
  requireCalibrated(*this, "the servo controller");
  // Active cameras: the servoed frame is the hand itself (eMc = identity), measured as
  // eMo = eMc1(theta_1) c1Mo by the loop.
  if (active) return ServoController(robot, Pose(), active->eMo_desired, pbvs, converged_translation_mm, converged_rotation_deg);
  return ServoController(robot, eMc1, cdMo, pbvs, converged_translation_mm, converged_rotation_deg);
}

}  // namespace asv
