// SPDX-License-Identifier: GPL-2.0-or-later
#include "sim/rig_calibration.h"

#include <Eigen/Dense>
#include <cmath>
#include <exception>
#include <functional>
#include <optional>
#include <random>
#include <sstream>
#include <string>

#include "calibration/second_camera.h"
#include "geometry/error.h"
#include "robot/inverse_kinematics.h"
#include "vision/detector.h"
#include "vision/target_pose.h"
#include "geometry/units.h"
#include "sim/worker.h"

namespace asv {
namespace {
/// The grid's pose in a camera from one rendered view (vpPose on the undistorted corners), if at
/// least 4 of its tags are detected; `pixels` (if given) receives the detected corners.
std::optional<JointView> gridView(const TargetSpec& grid, const TagRenderer& renderer, AprilTagDetector& detector, const CameraModel& cam,
                                  const Pose& cMo_true, const RenderOptions& ro, std::vector<Eigen::Vector2d>* corners = nullptr) {
  const vpImage<unsigned char> I = renderer.render(cam, cMo_true, ro);
  JointView v;
  std::vector<Eigen::Vector2d> pixels;
  if (aprilGridCorrespondences(grid, detector.detect(I), v.object, pixels) < 4) return std::nullopt;
  if (corners) *corners = pixels;
  for (const Eigen::Vector2d& p : pixels) v.normalised.push_back(cam.undistortToNormalized(p));
  // vpPose in normalised coordinates (a unit pinhole): the paper's distortion model is exact here.
  v.cMo = estimateTargetPose(v.object, v.normalised, vpCameraParameters(1.0, 1.0, 0.0, 0.0)).cMo;
  return v;
}
}  // namespace

namespace {

/// A random camera-1 pose looking at the grid centre from the printed side: tilted off the
/// normal, at a distance, the image x axis near the scenario's desired one, rolled.
Pose randomViewPose(const Scenario& sc, const RigCalibrationOptions& o, const Pose& rMo, const Eigen::Vector3d& centre_r, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d normal_r = rMo.q.rotate(Eigen::Vector3d::UnitZ());  // out of the printed face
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
  return Pose(Quaternion::fromRotationMatrix(R), position);
}

/// What both cameras saw over the views kept: the hand's poses, each camera's grid poses, and the
/// squared reprojection residuals of their corners.
struct RigViews {
  std::vector<Pose> rMe, c1Mo, c2Mo;
  double sq[2] = {0, 0};
  int npts[2] = {0, 0};
  /// Keeps one view seen by both cameras (and, with views_out, its ActiveRigViews).
  void keep(const Pose& rMe_view, std::optional<JointView> (&seen)[2], const std::vector<double> (&residuals)[2], std::vector<ActiveRigView>* views_out) {
    rMe.push_back(rMe_view);
    c1Mo.push_back(seen[0]->cMo);
    c2Mo.push_back(seen[1]->cMo);
    for (int k = 0; views_out && k < 2; ++k) {
      ActiveRigView a;
      a.camera = k + 1;
      a.station = static_cast<int>(rMe.size()) - 1;  // the hand still for both cameras' views
      a.cMo = seen[k]->cMo;
      a.object = std::move(seen[k]->object);
      a.normalised = std::move(seen[k]->normalised);
      views_out->push_back(std::move(a));
    }
    for (int k = 0; k < 2; ++k) {
      for (double r2 : residuals[k]) sq[k] += r2;
      npts[k] += static_cast<int>(residuals[k].size());
    }
  }
};

/// Hand-eye of each camera from the views, the second camera from the common target (eq 18), and
/// their errors against the TRUE rig.
void solveRig(const Scenario& sc, const RigCalibrationOptions& o, const RigViews& views, RigCalibrationResult& out) {
  for (int k = 0; k < 2; ++k) out.reprojection_rms_px[k] = views.npts[k] ? std::sqrt(views.sq[k] / views.npts[k]) : 0.0;
  out.views_used = static_cast<int>(views.rMe.size());
  if (out.views_used < 3) {
    throw DegenerateError("rig calibration: " + std::to_string(out.views_used) + " usable views of " + std::to_string(o.views) + " (" +
                          std::to_string(out.views_unreachable) + " unreachable, " + std::to_string(out.views_unseen) +
                          " where a camera saw fewer than 4 tags); at least 3 are needed");
  }
  out.hand_eye1 = calibrateHandEye(views.rMe, views.c1Mo, HandEyeSetup::EyeInHand, o.hand_eye);
  out.hand_eye2 = calibrateHandEye(views.rMe, views.c2Mo, HandEyeSetup::EyeInHand, o.hand_eye);
  out.eMc1 = out.hand_eye1.X;
  const SecondCameraResult second = calibrateSecondCamera(out.eMc1, views.c1Mo, views.c2Mo);
  out.c2Mc1 = second.c2Mc1;
  out.eMc2 = second.eMc2;
  out.error_eMc1 = distance(out.eMc1, sc.eMc1_true);
  out.error_eMc2 = distance(out.eMc2, sc.eMc2_true);
  out.error_c2Mc1 = distance(out.c2Mc1, sc.eMc2_true.inverse() * sc.eMc1_true);
}

}  // namespace

RigCalibrationResult calibrateRigInSimulation(const Scenario& sc, const RigCalibrationOptions& o, std::vector<ActiveRigView>* views_out) {
  if (o.grid.kind != TargetSpec::Kind::AprilGrid) throw InputError("rig calibration: the target must be an AprilGrid");
  if (o.views < 3) throw InputError("rig calibration: at least 3 views, got " + std::to_string(o.views));
  // The grid frame {o}: its centre where the scenario's tag is (same orientation) unless given.
  const Eigen::Vector3d centre_o = aprilGridCentre(o.grid);
  const Pose rMo = o.grid_at_tag ? sc.rMo * Pose(Quaternion(), -centre_o) : o.rMo;
  const Eigen::Vector3d centre_r = rMo.act(centre_o);
  const TagRenderer renderer(o.grid);
  // Noisy renders: segment quads on a blurred copy (corners refined on the original image).
  const double quad_sigma = o.render.noise_sigma > 0 ? 0.8 : 0.0;
  AprilTagDetector detector1(o.grid, true, 2.0, quad_sigma), detector2(o.grid, true, 2.0, quad_sigma);
  std::mt19937_64 rng(o.seed);
  RigCalibrationResult out;
  RigViews views;
  Eigen::VectorXd q = sc.q0;
  Worker other_core;  // camera 2 of each view
  for (int v = 0; v < o.views; ++v) {
    const Pose rMe_goal = randomViewPose(sc, o, rMo, centre_r, rng) * sc.eMc1_true.inverse();
    Eigen::VectorXd qv;
    if (!inverseKinematics(sc.robot, rMe_goal, q, qv) && !inverseKinematics(sc.robot, rMe_goal, sc.q0, qv)) {
      ++out.views_unreachable;
      continue;
    }
    q = qv;
    const Pose rMe = sc.robot.forwardKinematics(q);
    // Both cameras: render (TRUE rig), detect, grid pose from the undistorted corners.
    std::optional<JointView> seen[2];
    std::vector<double> residuals[2];
    const auto observe = [&](int k, const CameraModel& cam, const Pose& eMc, AprilTagDetector& det) {
      RenderOptions ro = o.render;
      ro.seed = o.render.seed + static_cast<std::uint64_t>(v) * 2 + static_cast<std::uint64_t>(k);
      std::vector<Eigen::Vector2d> pixels;
      const std::optional<JointView> view = gridView(o.grid, renderer, det, cam, (rMe * eMc).inverse() * rMo, ro, &pixels);
      if (!view) return;
      seen[k] = view;
      for (std::size_t i = 0; i < view->object.size(); ++i) {
        Eigen::Vector2d uv;
        if (cam.project(view->cMo.act(view->object[i]), uv)) residuals[k].push_back((uv - pixels[i]).squaredNorm());
      }
    };
    other_core.alongside([&] { observe(1, sc.camera2, sc.eMc2_true, detector2); }, [&] { observe(0, sc.camera1, sc.eMc1_true, detector1); });
    if (!seen[0] || !seen[1]) {
      ++out.views_unseen;
      continue;
    }
    views.keep(rMe, seen, residuals, views_out);
  }
  solveRig(sc, o, views, out);
  return out;
}


namespace {
void checkJointOptions(const Scenario& sc, const JointCalibrationOptions& o) {
  if (!sc.active) throw InputError("joint calibration: scenario '" + sc.name + "' has no camera joints (camera1_joints / camera2_joints)");
  if (o.grid.kind != TargetSpec::Kind::AprilGrid) throw InputError("joint calibration: the target must be an AprilGrid");
  if (o.settings < 3 || o.settings % 2 == 0) throw InputError("joint calibration: an odd count of settings per joint, at least 3, got " + std::to_string(o.settings));
  if (o.stations < 1) throw InputError("joint calibration: at least 1 station, got " + std::to_string(o.stations));
  if (o.readings_per_view < 1 || o.readings_per_view > 100000) {
    throw InputError("joint calibration: readings per view must be 1..100000, got " + std::to_string(o.readings_per_view));
  }
}

/// The hand poses where camera c (joints at zero, as believed: eMc_zero) has the goal view of the
/// tag, then orbits of that view about the tag's x and y axes.
std::vector<Pose> jointStations(const Scenario& sc, const JointCalibrationOptions& o, int c, const Pose& eMc_zero) {
  std::vector<Pose> stations;
  for (int h = 0; h < o.stations; ++h) {
    const Eigen::Vector3d about = h % 2 == 1 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const double angle = h == 0 ? 0.0 : (h % 4 < 2 ? 1.0 : -1.0) * 12.0 * kRadPerDeg;
    const Pose oMc = Pose(Quaternion::fromAxisAngle(about, angle), Eigen::Vector3d::Zero()) * sc.cdMo.inverse();
    const Pose rMe = sc.rMo * oMc * eMc_zero.inverse();
    Eigen::VectorXd q;
    if (!inverseKinematics(sc.robot, rMe, sc.q0, q)) {
      throw DegenerateError("joint calibration: camera " + std::to_string(c) + "'s station " + std::to_string(h + 1) + " is out of the arm's reach");
    }
    stations.push_back(rMe);
  }
  return stations;
}

/// Steps each camera joint through its settings at each station and fits its axis from the grid's
/// poses; with `views_out`, the other camera (its joints at zero) looks too, from the same station.
class JointStepper {
 public:
  JointStepper(const Scenario& sc, const JointCalibrationOptions& o, std::vector<ActiveRigView>* views_out)
      : sc_(sc), o_(o), views_out_(views_out), rMo_(sc.rMo * Pose(Quaternion(), -aprilGridCentre(o.grid))), renderer_(o.grid),
        detector_(o.grid, true, 2.0, o.render.noise_sigma > 0 ? 0.8 : 0.0), partner_detector_(o.grid, true, 2.0, o.render.noise_sigma > 0 ? 0.8 : 0.0),
        rng_(o.seed), partner_rng_(o.seed ^ 0x9e3779b97f4a7c15ULL) {}  // the partner's own stream: the joint's readings stay as without views

  JointCalibrationResult calibrate(int c, const std::vector<Pose>& stations, std::size_t j) {
    const std::vector<ScrewJoint> joints = sc_.active->truth(c).joints();
    JointCalibrationResult res;
    res.camera = c;
    res.joint = static_cast<int>(j) + 1;
    const JointLimits& l = joints[j].limits;
    const double span = std::min({o_.span_deg * kRadPerDeg, 0.8 * l.position_max, -0.8 * l.position_min});
    std::vector<JointView> views;
    std::optional<std::size_t> reference;  // the zero setting at the first station
    for (std::size_t h = 0; h < stations.size(); ++h) {
      for (int i = 0; i < o_.settings; ++i) {
        Eigen::VectorXd theta = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(joints.size()));
        const bool zero = 2 * i == o_.settings - 1;
        theta[static_cast<Eigen::Index>(j)] = zero ? 0.0 : -span + 2 * span * i / (o_.settings - 1);
        RenderOptions ro = o_.render;
        ro.seed = o_.seed * 7919 + static_cast<std::uint64_t>(c * 100000 + static_cast<int>(j) * 10000 + static_cast<int>(h) * 100 + i);
        std::optional<JointView> view = look(c, h, stations[h], theta, ro);
        if (!view) {
          ++res.views_unseen;
          continue;
        }
        const Eigen::VectorXd reading = averagedReading(c, theta, rng_);
        view->reading_rad = reading[static_cast<Eigen::Index>(j)];
        view->station = static_cast<int>(h);
        if (views_out_) keep(c, stationId(c, h), reading, *view);
        if (zero && h == 0) reference = views.size();
        views.push_back(std::move(*view));
      }
    }
    const std::string which = "joint calibration: camera " + std::to_string(c) + " joint " + std::to_string(j + 1) + ": ";
    if (views.size() < 3) throw DegenerateError(which + std::to_string(views.size()) + " usable views of " + std::to_string(o_.settings));
    if (!reference) throw DegenerateError(which + "the grid gave no pose at the kinematic zero of the first station");
    res.fit = fitJointAxis(views, *reference, c == 1 ? sc_.eMc1 : sc_.eMc2);
    res.error = lineError(res.fit.axis_in_E, res.fit.point_in_E, joints[j].axis, joints[j].point);
    const Eigen::VectorXd& offsets = sc_.active->encoders[c - 1].zero_offset_rad;
    res.zero_offset_error_rad = res.fit.zero_offset_rad - (static_cast<Eigen::Index>(j) < offsets.size() ? offsets[static_cast<Eigen::Index>(j)] : 0.0);
    return res;
  }

 private:
  /// Station ids for refineActiveRig: after the rig calibration's (one per view), one per hand pose.
  static int stationId(int c, std::size_t h) { return 1'000'000 + c * 1000 + static_cast<int>(h); }

  /// Camera c's encoders at rest at theta, read readings_per_view times and averaged.
  Eigen::VectorXd averagedReading(int c, const Eigen::VectorXd& theta, std::mt19937_64& rng) const {
    Eigen::VectorXd reading = Eigen::VectorXd::Zero(theta.size());
    for (int r = 0; r < o_.readings_per_view; ++r) reading += sc_.active->encoders[c - 1].read(theta, rng);
    return reading / o_.readings_per_view;
  }

  void keep(int camera, int station, const Eigen::VectorXd& reading, const JointView& view) {
    ActiveRigView a;
    a.camera = camera;
    a.station = station;
    a.reading_rad = reading;
    a.cMo = view.cMo;
    a.object = view.object;
    a.normalised = view.normalised;
    views_out_->push_back(std::move(a));
  }

  /// Camera c's view at joint setting theta from the hand at `station` and, with views wanted, the
  /// other camera's (on the other core), kept at once.
  std::optional<JointView> look(int c, std::size_t h, const Pose& station, const Eigen::VectorXd& theta, const RenderOptions& ro) {
    const int other = 3 - c;
    const CameraMount& om = sc_.active->truth(other);
    const Eigen::VectorXd at_rest = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(om.dof()));
    std::optional<JointView> partner, view;
    std::function<void()> partner_look;
    if (views_out_) {
      partner_look = [&] {
        RenderOptions pro = ro;
        pro.seed = ro.seed * 31 + 17;
        partner = gridView(o_.grid, renderer_, partner_detector_, other == 1 ? sc_.camera1 : sc_.camera2, (station * om.eMc(at_rest)).inverse() * rMo_, pro);
      };
    }
    const CameraModel& cam = c == 1 ? sc_.camera1 : sc_.camera2;
    other_core_.alongside(partner_look, [&] { view = gridView(o_.grid, renderer_, detector_, cam, (station * sc_.active->truth(c).eMc(theta)).inverse() * rMo_, ro); });
    if (partner) keep(other, stationId(c, h), averagedReading(other, at_rest, partner_rng_), *partner);
    return view;
  }

  const Scenario& sc_;
  const JointCalibrationOptions& o_;
  std::vector<ActiveRigView>* views_out_;
  Pose rMo_;  // the grid centred on the tag
  TagRenderer renderer_;
  AprilTagDetector detector_, partner_detector_;
  Worker other_core_;  // the other camera's view of each station
  std::mt19937_64 rng_, partner_rng_;
};
}  // namespace

std::vector<JointCalibrationResult> calibrateCameraJointsInSimulation(const Scenario& sc, const JointCalibrationOptions& o,
                                                                      std::vector<ActiveRigView>* views_out) {
  checkJointOptions(sc, o);
  JointStepper stepper(sc, o, views_out);
  std::vector<JointCalibrationResult> out;
  for (int c = 1; c <= 2; ++c) {
    const std::vector<Pose> stations = jointStations(sc, o, c, c == 1 ? sc.eMc1 : sc.eMc2);
    for (std::size_t j = 0; j < sc.active->truth(c).joints().size(); ++j) out.push_back(stepper.calibrate(c, stations, j));
  }
  return out;
}

void applyJointCalibration(Scenario& s, const std::vector<JointCalibrationResult>& results) {
  if (!s.active) throw InputError("joint calibration: scenario '" + s.name + "' has no camera joints");
  auto active = std::make_shared<ActiveCameras>(*s.active);
  for (const JointCalibrationResult& r : results) {
    std::vector<ScrewJoint>& joints = active->model_joints[r.camera - 1];
    const auto j = static_cast<std::size_t>(r.joint - 1);
    if (j >= joints.size()) throw InputError("joint calibration: camera " + std::to_string(r.camera) + " has no joint " + std::to_string(r.joint));
    joints[j].axis = r.fit.axis_in_E;
    joints[j].point = r.fit.point_in_E;
    active->model_zero_offset_rad[r.camera - 1][static_cast<Eigen::Index>(j)] = r.fit.zero_offset_rad;
  }
  s.active = std::move(active);
}

ActiveRigCalibrationResult refineActiveRigInSimulation(const Scenario& sc, const std::vector<JointCalibrationResult>& joints,
                                                       const std::vector<ActiveRigView>& views, const ActiveRigOptions& options) {
  if (!sc.active) throw InputError("active rig calibration: scenario '" + sc.name + "' has no camera joints (camera1_joints / camera2_joints)");
  ActiveRigModel initial;
  initial.eMc_zero[0] = sc.eMc1;
  initial.eMc_zero[1] = sc.eMc2;
  for (int c = 0; c < 2; ++c) {
    const std::vector<ScrewJoint>& model = sc.active->model_joints[c];
    for (std::size_t j = 0; j < model.size(); ++j) {
      ActiveRigJoint a;
      a.axis_in_E = model[j].axis;
      a.point_in_E = model[j].point;
      a.zero_offset_rad = sc.active->model_zero_offset_rad[c][static_cast<Eigen::Index>(j)];
      // The joint's own fit, where there is one.
      for (const JointCalibrationResult& r : joints) {
        if (r.camera != c + 1 || r.joint != static_cast<int>(j) + 1) continue;
        a.axis_in_E = r.fit.axis_in_E;
        a.point_in_E = r.fit.point_in_E;
        a.zero_offset_rad = r.fit.zero_offset_rad;
      }
      initial.joints[c].push_back(a);
    }
  }
  ActiveRigCalibrationResult out;
  out.alone = joints;
  out.refinement = refineActiveRig(views, initial, options);
  const ActiveRigModel& m = out.refinement.model;
  out.eMc1 = m.eMc_zero[0];
  out.eMc2 = m.eMc_zero[1];
  out.error_eMc1 = distance(out.eMc1, sc.eMc1_true);
  out.error_eMc2 = distance(out.eMc2, sc.eMc2_true);
  out.error_c2Mc1 = distance(out.eMc2.inverse() * out.eMc1, sc.eMc2_true.inverse() * sc.eMc1_true);
  for (const JointCalibrationResult& alone : joints) {
    JointCalibrationResult r = alone;
    const ActiveRigJoint& a = m.joints[r.camera - 1][static_cast<std::size_t>(r.joint - 1)];
    r.fit.axis_in_E = a.axis_in_E;
    r.fit.point_in_E = a.point_in_E;
    r.fit.zero_offset_rad = a.zero_offset_rad;
    r.fit.reprojection_rms = out.refinement.rms_after_camera[r.camera - 1];
    const ScrewJoint truth = sc.active->truth(r.camera).joints()[static_cast<std::size_t>(r.joint - 1)];
    r.error = lineError(a.axis_in_E, a.point_in_E, truth.axis, truth.point);
    const Eigen::VectorXd& offsets = sc.active->encoders[r.camera - 1].zero_offset_rad;
    r.zero_offset_error_rad = a.zero_offset_rad - (r.joint - 1 < offsets.size() ? offsets[r.joint - 1] : 0.0);
    out.joints.push_back(r);
  }
  return out;
}

void applyActiveRigCalibration(Scenario& s, const ActiveRigCalibrationResult& r) {
  applyJointCalibration(s, r.joints);
  s.eMc1 = r.eMc1;
  s.eMc2 = r.eMc2;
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

Scenario loadCalibratedScenario(const std::string& file, double duration_s) {
  Scenario s = loadScenario(file, duration_s);
  runScenarioCalibration(s);
  return s;
}

}  // namespace asv
