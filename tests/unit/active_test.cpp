// SPDX-License-Identifier: GPL-2.0-or-later
// Active cameras (docs/active.md): the camera mounts' kinematics against an independent
// formulation, gaze control, the scenario schema and the in-process loop.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <regex>

#include "geometry/error.h"
#include "geometry/units.h"
#include "messaging/node.h"
#include "calibration/active_rig.h"
#include "calibration/joint_axis.h"
#include "paper/active_hemisphere.h"
#include "sim/active_scenario.h"
#include "sim/rig_calibration.h"
#include "sim/simulation.h"
#include "support/test_util.h"

using namespace asv;

namespace {

ScrewJoint joint(const Eigen::Vector3d& axis, const Eigen::Vector3d& point, double lim_deg = 30, double vmax_deg_s = 120) {
  ScrewJoint j;
  j.axis = axis;
  j.point = point;
  j.limits.position_min = -lim_deg * kRadPerDeg;
  j.limits.position_max = lim_deg * kRadPerDeg;
  j.limits.velocity_max = vmax_deg_s * kRadPerDeg;
  return j;
}

/// A rotation by `angle` about the line through `p` along `u`, as a 4x4 matrix (Rodrigues by Eigen).
Eigen::Matrix4d aboutLine(const Eigen::Vector3d& u, const Eigen::Vector3d& p, double angle) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, u.normalized()).toRotationMatrix();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = p - R * p;
  return T;
}

std::string activeText() {
  std::ifstream in(test::sourcePath("config/scenario/active.yaml"));
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// A scenario from `text` (a file of config/scenario/ with its relative paths made absolute),
/// written to a temporary file of its own.
Scenario loadText(const std::string& text) {
  static int count = 0;
  const std::string file = (std::filesystem::temp_directory_path() /
                            ("asv_active_test_" + std::to_string(::getpid()) + "_" + std::to_string(count++) + ".yaml")).string();
  std::ofstream(file) << std::regex_replace(text, std::regex(R"(\.\./)"), test::sourcePath("config/"));
  struct Remove {
    std::string f;
    ~Remove() { std::remove(f.c_str()); }
  } remove{file};
  return loadScenario(file);
}

}  // namespace

TEST(CameraMount, ForwardKinematicsIsTheProductOfRotationsAboutTheAxisLines) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-0.5, 0.5), coord(-0.2, 0.2);
  for (int trial = 0; trial < 50; ++trial) {
    const Pose zero(test::randomQuaternion(rng), Eigen::Vector3d(coord(rng), coord(rng), coord(rng)));
    const Eigen::Vector3d u1 = test::randomUnitVector(rng), u2 = test::randomUnitVector(rng);
    const Eigen::Vector3d p1(coord(rng), coord(rng), coord(rng)), p2(coord(rng), coord(rng), coord(rng));
    const CameraMount mount(zero, {joint(u1, p1), joint(u2, p2)});
    const Eigen::Vector2d th(angle(rng), angle(rng));
    const Eigen::Matrix4d expected = aboutLine(u1, p1, th[0]) * aboutLine(u2, p2, th[1]) * zero.matrix();
    EXPECT_LT((mount.eMc(th).matrix() - expected).norm(), 1e-12) << "trial " << trial;
    // A point on the first axis does not move under the first joint alone.
    const CameraMount pan(zero, {joint(u1, p1)});
    const Pose moved = pan.eMc(Eigen::VectorXd::Constant(1, th[0])) * zero.inverse();
    EXPECT_LT((moved.act(p1 + 0.3 * u1) - (p1 + 0.3 * u1)).norm(), 1e-12);
  }
  const CameraMount fixed(Pose(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitZ(), 0.2), Eigen::Vector3d(0.1, 0, 0)));
  EXPECT_EQ(fixed.dof(), 0U);
  EXPECT_LT((fixed.eMc(Eigen::VectorXd()).matrix() - fixed.zero().matrix()).norm(), 1e-15);
  EXPECT_THROW(fixed.eMc(Eigen::VectorXd::Zero(1)), InputError);
  EXPECT_THROW(CameraMount(Pose(), {joint(Eigen::Vector3d::UnitX(), Eigen::Vector3d::Zero()), joint(Eigen::Vector3d::UnitY(), Eigen::Vector3d::Zero()),
                                         joint(Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero())}), InputError);
}

TEST(CameraMount, CameraJacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(11);
  const CameraMount mount(Pose(test::randomQuaternion(rng), Eigen::Vector3d(0.01, 0.06, 0.13)),
                          {joint(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-0.01, 0.06, 0.1)), joint(Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(-0.01, 0.06, 0.1))});
  const Eigen::Vector2d th(0.2, -0.15);
  const Jacobian J = mount.jacobianCamera(th);
  const double h = 1e-7;
  for (int i = 0; i < 2; ++i) {
    Eigen::Vector2d dth = th;
    dth[i] += h;
    // The camera's motion in its own frame: cMc' = eMc(th)^-1 eMc(th + h).
    const Pose d = mount.eMc(th).inverse() * mount.eMc(dth);
    const Eigen::Vector3d v = d.t / h;
    const Eigen::Vector3d w = 2.0 * Eigen::Vector3d(d.q.x, d.q.y, d.q.z) * (d.q.w < 0 ? -1 : 1) / h;
    EXPECT_LT((J.col(i).head<3>() - v).norm(), 1e-5) << "joint " << i;
    EXPECT_LT((J.col(i).tail<3>() - w).norm(), 1e-5) << "joint " << i;
  }
}

TEST(Gaze, PanTiltCentresAStillPointAndRespectsItsLimits) {
  const Pose zero(Quaternion(), Eigen::Vector3d(0.0, 0.06, 0.135));
  const CameraMount mount(zero, {joint(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0.06, 0.1), 30, 120),
                                 joint(Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0.06, 0.1), 20, 90)});
  GazeOptions o;
  const double dt = 1.0 / 30;
  // A point 8 deg off the axis both ways at 0.4 m: centred, every rate within its limit.
  const Eigen::Vector3d eP = zero.act(Eigen::Vector3d(0.4 * std::tan(8 * kRadPerDeg), -0.4 * std::tan(8 * kRadPerDeg), 0.4));
  Eigen::VectorXd th = Eigen::VectorXd::Zero(2);
  for (int k = 0; k < 60; ++k) {
    const Eigen::VectorXd rate = gazeRates(mount, th, mount.eMc(th).inverse().act(eP), Eigen::Matrix<double, 6, 1>::Zero(), o, dt);
    EXPECT_LE(std::abs(rate[0]), 120 * kRadPerDeg * (1 + 1e-12));
    EXPECT_LE(std::abs(rate[1]), 90 * kRadPerDeg * (1 + 1e-12));
    th += rate * dt;
  }
  const Eigen::Vector3d cP = mount.eMc(th).inverse().act(eP);
  EXPECT_LT(std::hypot(cP.x(), cP.y()) / cP.z(), 1e-4) << "normalised error left after 2 s";
  // A point 45 deg off the pan axis's reach: the pan stops at its 30 deg limit and holds there.
  const Eigen::Vector3d far = zero.act(Eigen::Vector3d(0, -0.4 * std::tan(45 * kRadPerDeg), 0.4));
  th.setZero();
  for (int k = 0; k < 90; ++k) {
    th += gazeRates(mount, th, mount.eMc(th).inverse().act(far), Eigen::Matrix<double, 6, 1>::Zero(), o, dt) * dt;
    ASSERT_LE(std::abs(th[0]), 30 * kRadPerDeg + 1e-12);
    ASSERT_LE(std::abs(th[1]), 20 * kRadPerDeg + 1e-12);
  }
  EXPECT_NEAR(std::abs(th[0]), 30 * kRadPerDeg, 1e-9);
  EXPECT_THROW(gazeRates(mount, th, Eigen::Vector3d(0, 0, -1), Eigen::Matrix<double, 6, 1>::Zero(), o, dt), DegenerateError);
}

TEST(Gaze, HandTwistInCameraIsTheCarriedFramesMotion) {
  // A frame carried by the hand: its twist from the hand's against finite differences of
  // wMc(t) = wMe(t) eMc, the hand moving by its twist (v, omega in {E}) from a pose of its own.
  const Pose eMc(Quaternion::fromEulerXYZ({0.3, -0.2, 0.9}), Eigen::Vector3d(0.05, -0.07, 0.13));
  const Pose wMe0(Quaternion::fromEulerXYZ({-0.4, 0.1, 0.2}), Eigen::Vector3d(0.3, 0.2, 0.5));
  Eigen::Matrix<double, 6, 1> v_e;
  v_e << 0.1, -0.2, 0.05, 0.4, -0.3, 0.7;
  const double h = 1e-6;
  // The hand after h: a body-frame twist, wMe(h) = wMe0 exp(h [v_e]) (to first order).
  const Eigen::Vector3d omega = v_e.tail<3>();
  const Pose step(Quaternion::fromAxisAngle(omega.normalized(), omega.norm() * h), v_e.head<3>() * h);
  const Pose wMc0 = wMe0 * eMc, wMc1 = wMe0 * step * eMc;
  const Pose d = wMc0.inverse() * wMc1;  // the carried frame's motion, in itself
  const Eigen::Matrix<double, 6, 1> v_c = handTwistInCamera(eMc, v_e);
  EXPECT_LT((d.t / h - v_c.head<3>()).norm(), 1e-5);
  const Eigen::AngleAxisd aa(d.rotation());
  EXPECT_LT((aa.axis() * aa.angle() / h - v_c.tail<3>()).norm(), 1e-5);
}

TEST(Gaze, FeedForwardCancelsTheHandsOwnRotation) {
  // The hand turns at 20 deg/s about the pan axis's direction for 1 s (the pan stays inside its
  // 30 deg): feedback alone lags by rate / gain, feed-forward leaves (almost) no error.
  const Pose zero(Quaternion(), Eigen::Vector3d(0.0, 0.06, 0.135));
  const CameraMount mount(zero, {joint(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0.06, 0.1), 30, 120)});
  const double dt = 1.0 / 300, w = 20 * kRadPerDeg;
  double errors[2];
  for (int ff = 0; ff < 2; ++ff) {
    GazeOptions o;
    o.feedforward = ff == 1;
    Eigen::VectorXd th = Eigen::VectorXd::Zero(1);
    const Eigen::Vector3d oP(0, 0.06, 0.535);  // in the hand at t = 0, 0.4 m ahead of the camera
    double hand_angle = 0;
    for (int k = 0; k < 300; ++k) {
      const Pose wMe(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitX(), hand_angle), Eigen::Vector3d::Zero());
      const Pose eMc = mount.eMc(th);
      // The camera twist the hand's rotation causes, in the camera frame.
      Eigen::Matrix<double, 6, 1> v_e = Eigen::Matrix<double, 6, 1>::Zero();
      v_e(3) = w;
      const Eigen::Matrix<double, 6, 1> v = handTwistInCamera(eMc, v_e);
      th += gazeRates(mount, th, (wMe * eMc).inverse().act(oP), v, o, dt) * dt;
      hand_angle += w * dt;
    }
    const Pose wMe(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitX(), hand_angle), Eigen::Vector3d::Zero());
    const Eigen::Vector3d cP = (wMe * mount.eMc(th)).inverse().act(oP);
    errors[ff] = std::hypot(cP.x(), cP.y()) / cP.z();
  }
  EXPECT_GT(errors[0], 0.02);   // ~ tan(w / gain): 3.3 deg
  EXPECT_LT(errors[1], 2e-3);
}

TEST(ActiveScenario, LoadsTheJointsAndTheHandsGoal) {
  const Scenario sc = loadScenario(test::sourcePath("config/scenario/active.yaml"));
  ASSERT_TRUE(sc.active);
  EXPECT_EQ(sc.active->true1.dof(), 1U);
  EXPECT_EQ(sc.active->true2.dof(), 1U);
  // The hand's goal is where the fixed rig's hand ends: camera 1 at cdMo with its joint at zero.
  EXPECT_LT(distance(sc.active->eMo_desired, sc.eMc1_true * sc.cdMo).translation_m, 1e-12);
  EXPECT_NEAR(sc.active->encoders[0].noise_sigma_rad[0], 0.01 * kRadPerDeg, 1e-15);
  const Scenario pt = loadScenario(test::sourcePath("config/scenario/active_pan_tilt.yaml"));
  EXPECT_EQ(pt.active->true1.dof(), 2U);
  EXPECT_FALSE(loadScenario(test::sourcePath("config/scenario/default.yaml")).active);
}

TEST(ActiveScenario, BadJointsAreRefusedNamingTheField) {
  const std::string text = activeText();
  const std::string pan1 = "{axis_in_E: [1, 0, 0], point_in_E_mm: [-10.3, 60.3, 100.0], limits_deg: [-30, 30]";
  ASSERT_NE(text.find(pan1), std::string::npos);
  const auto expectRefused = [&](const std::string& changed, const std::string& field) {
    try {
      loadText(changed);
      ADD_FAILURE() << "accepted: " << field;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  const auto with = [&](const std::string& replacement) { return std::regex_replace(text, std::regex(std::regex_replace(pan1, std::regex(R"([\[\]\{\}\.])"), R"(\$&)")), replacement); };
  expectRefused(with("{axis_in_E: [0, 0, 0], point_in_E_mm: [-10.3, 60.3, 100.0], limits_deg: [-30, 30]"), "axis_in_E");
  expectRefused(with("{axis_in_E: [1, 0, 0], point_in_E_mm: [-10.3, 60.3, 100.0], limits_deg: [30, -30]"), "limits_deg");
  expectRefused(with("{axis_in_E: [1, 0, .nan], point_in_E_mm: [-10.3, 60.3, 100.0], limits_deg: [-30, 30]"), "axis_in_E");
  expectRefused(with("{axis_in_E: [1, 0, 0], point_in_E_mm: [-10.3, 60.3], limits_deg: [-30, 30]"), "point_in_E_mm");
  expectRefused(with("{axis_in_E: [1, 0, 0], point_in_E_mm: [-10.3, 60.3, 100.0], limits_deg: [-30, 30], spin: 2"), "spin");
  expectRefused(with("{axis_in_E: [1, 0, 0], point_in_E_mm: [-10.3, 60.3, 100.0], limits_deg: [-30, 30], initial_deg: 40"), "initial_deg");
  std::string three = text;
  const std::string line = "  - " + pan1;
  const std::size_t at = three.find(line);
  const std::string whole = three.substr(at, three.find('\n', at) - at + 1);
  three.insert(at, whole + whole);
  expectRefused(three, "camera1_joints");
  // eMo_desired and gaze belong to active cameras.
  std::ifstream in(test::sourcePath("config/scenario/default.yaml"));
  const std::string fixed(std::istreambuf_iterator<char>(in), {});
  expectRefused(fixed + "gaze: {gain_per_s: 3}\n", "gaze");
  expectRefused(std::regex_replace(text, std::regex("gaze: \\{gain_per_s: 6"), "gaze: {gain_per_s: -6"), "gain_per_s");
}

TEST(ActiveSimulation, BothCamerasKeepTheTagAndTheHandReachesItsGoal) {
  const Scenario sc = loadCalibratedScenario(test::sourcePath("config/scenario/active.yaml"));
  const SimulationResult r = runSimulation(sc);
  ASSERT_TRUE(r.converged);
  // Issue 14's targets: within 150 iterations, the hand's TRUE error <= 1 mm / 0.2 deg.
  EXPECT_LE(r.iterations, 150);
  EXPECT_LE(r.log.back().true_translation_mm, 1.0);
  EXPECT_LE(r.log.back().true_rotation_deg, 0.2);
  int first = -1, stereo_after = 0;
  double sq = 0;
  int n_est = 0;
  for (std::size_t k = 0; k < r.log.size(); ++k) {
    const StepLog& l = r.log[k];
    if (first < 0 && l.cameras_used == 2) first = static_cast<int>(k);
    stereo_after += first >= 0 && l.cameras_used == 2;
    ASSERT_EQ(l.theta1.size(), 1);
    ASSERT_EQ(l.theta2.size(), 1);
    EXPECT_LE(std::abs(l.theta1[0]), 30 * kRadPerDeg + 1e-12);
    if (k > 0) {
      // The camera joints' speed limit (120 deg/s) between frames.
      EXPECT_LE(std::abs(l.theta2[0] - r.log[k - 1].theta2[0]) / sc.dt_s, 120 * kRadPerDeg * (1 + 1e-9));
    }
    if (l.estimate_error_c1_mm.allFinite() && l.cameras_used == 2) {
      sq += l.estimate_error_c1_mm.squaredNorm();
      ++n_est;
    }
  }
  // The gaze acquires the tag in both views within 3 frames from the fixed rig's start (camera 2
  // starts blind) and keeps it in >= 99 % of the frames from then on.
  ASSERT_GE(first, 0);
  EXPECT_LE(first, 3);
  EXPECT_GE(stereo_after, 0.99 * static_cast<double>(r.log.size() - static_cast<std::size_t>(first)));
  // The stereo pose uses the rig of each frame, c2Mc1(theta): with a fixed c2Mc1 the pans (up to
  // 21 deg) would throw it off by centimetres.
  ASSERT_GT(n_est, 0);
  EXPECT_LT(std::sqrt(sq / n_est), 2.0) << "RMS stereo pose error (mm)";
  // The cameras ended turned: the rig verged.
  EXPECT_GT(std::abs(r.log.back().theta1[0] - r.log.back().theta2[0]), 10 * kRadPerDeg);
}

TEST(ActiveSimulation, AnUnknownZeroOffsetShowsInTheTrueErrorAndItsValueRemovesIt) {
  // Camera 1's encoder reads 0.5 deg more than its joint's angle. Believed zero: the hand's goal,
  // measured through camera 1, is missed by ~ 0.5 deg; believed 0.5 deg: met again.
  const std::string text = activeText();
  const std::string key = "max_velocity_deg_s: 120, encoder_noise_deg: 0.01}";
  const std::size_t at = text.find(key);
  ASSERT_NE(at, std::string::npos);
  double rot[2];
  for (int known = 0; known < 2; ++known) {
    std::string t = text;
    t.replace(at, key.size(), std::string("max_velocity_deg_s: 120, encoder_noise_deg: 0.01, zero_offset_deg: 0.5") +
                                  (known ? ", believed_zero_offset_deg: 0.5}" : "}"));
    Scenario sc = loadText(t);
    runScenarioCalibration(sc);
    const SimulationResult r = runSimulation(sc);
    ASSERT_TRUE(r.converged);
    rot[known] = r.log.back().true_rotation_deg;
  }
  EXPECT_GT(rot[0], 0.35);
  EXPECT_LT(rot[1], 0.2);
}

namespace {
/// Views of a 7 x 7 grid of points (0.3 m) by a camera turned about one joint, hand still: exact, or
/// with Gaussian noise of `sigma` (normalised units) on the image points.
std::vector<JointView> jointViews(const CameraMount& mount, const Pose& cMo_zero, const std::vector<double>& angles, double offset, double sigma,
                                  std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Pose eMo = mount.eMc(Eigen::VectorXd::Zero(1)) * cMo_zero;
  std::vector<JointView> views;
  for (double a : angles) {
    JointView v;
    v.reading_rad = a + offset;
    const Pose cMo = mount.eMc(Eigen::VectorXd::Constant(1, a)).inverse() * eMo;
    for (int i = 0; i < 7; ++i) {
      for (int j = 0; j < 7; ++j) {
        const Eigen::Vector3d P(-0.15 + 0.05 * i, -0.15 + 0.05 * j, 0);
        const Eigen::Vector3d C = cMo.act(P);
        v.object.push_back(P);
        v.normalised.push_back(C.head<2>() / C.z() + sigma * Eigen::Vector2d(n(rng), n(rng)));
      }
    }
    v.cMo = cMo;  // the closed form's input: exact here; the refinement reads the points
    views.push_back(v);
  }
  return views;
}
}  // namespace

TEST(JointAxis, RecoversTheAxisPointAndZeroOffsetOfARevoluteJoint) {
  std::mt19937_64 rng(5);
  const Pose eMc_zero(Quaternion::fromAxisAngle(Eigen::Vector3d(1, 2, 3), 0.05), Eigen::Vector3d(-0.0103, 0.0603, 0.1357));
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 0.05, -0.02).normalized(), point(-0.0103, 0.0603, 0.1);
  const CameraMount mount(eMc_zero, {joint(axis, point)});
  const Pose cMo_zero(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitX(), M_PI), Eigen::Vector3d(0, 0.02, 0.35));
  std::vector<double> angles;
  angles.reserve(11);
  for (int i = 0; i < 11; ++i) angles.push_back((-15 + 3 * i) * kRadPerDeg);
  const double offset = 0.7 * kRadPerDeg;
  // Exact data: the closed form alone (no points) and refined both recover the joint.
  std::vector<JointView> exact = jointViews(mount, cMo_zero, angles, offset, 0.0, rng);
  std::vector<JointView> poses_only = exact;
  for (JointView& v : poses_only) v.object.clear(), v.normalised.clear();
  for (const std::vector<JointView>* vs : {&poses_only, &exact}) {
    const JointAxisFit f = fitJointAxis(*vs, 5, eMc_zero);
    const LineError e = lineError(f.axis_in_E, f.point_in_E, axis, point);
    EXPECT_LT(e.direction_rad, 1e-8);
    EXPECT_LT(e.point_m, 1e-8);
    EXPECT_NEAR(f.zero_offset_rad, offset, 1e-9);
    EXPECT_NEAR(f.gain, 1.0, 1e-8);
    EXPECT_EQ(f.refined, vs == &exact);
  }
  // Noise of 0.1 px at a 1000 px focal length on 49 points a view: the refined joint within the
  // issue's bounds (0.05 deg, 0.2 mm, 0.05 deg) over 20 seeds.
  for (int seed = 0; seed < 20; ++seed) {
    std::mt19937_64 r(100 + static_cast<std::uint64_t>(seed));
    const JointAxisFit f = fitJointAxis(jointViews(mount, cMo_zero, angles, offset, 1e-4, r), 5, eMc_zero);
    const LineError e = lineError(f.axis_in_E, f.point_in_E, axis, point);
    EXPECT_LT(e.direction_rad * kDegPerRad, 0.05) << "seed " << seed;
    EXPECT_LT(e.point_m * 1e3, 0.2) << "seed " << seed;
    EXPECT_LT(std::abs(f.zero_offset_rad - offset) * kDegPerRad, 0.05) << "seed " << seed;
  }
  // A second hand station (the target seen from elsewhere) joins the refinement, exact as well.
  std::vector<JointView> two = exact;
  const Pose cMo_other(Quaternion::fromAxisAngle(Eigen::Vector3d(1, 0.2, 0), M_PI - 0.2), Eigen::Vector3d(0.03, 0.0, 0.4));
  for (JointView& v : jointViews(mount, cMo_other, angles, offset, 0.0, rng)) {
    v.station = 1;
    two.push_back(v);
  }
  const JointAxisFit f2 = fitJointAxis(two, 5, eMc_zero);
  EXPECT_EQ(f2.stations, 2);
  EXPECT_LT(lineError(f2.axis_in_E, f2.point_in_E, axis, point).point_m, 1e-8);
  // Bad input.
  EXPECT_THROW(fitJointAxis({exact[0], exact[1]}, 0, eMc_zero), InputError);
  EXPECT_THROW(fitJointAxis(exact, 11, eMc_zero), InputError);
  std::vector<JointView> nan = exact;
  nan[3].reading_rad = NAN;
  EXPECT_THROW(fitJointAxis(nan, 5, eMc_zero), InputError);
  std::vector<JointView> still(5, exact[5]);
  EXPECT_THROW(fitJointAxis(still, 0, eMc_zero), DegenerateError);
  // Two joints' motions mixed (the axis jumps by 90 deg): not one revolute joint.
  const CameraMount other(eMc_zero, {joint(Eigen::Vector3d::UnitY(), point)});
  std::vector<JointView> mixed = jointViews(mount, cMo_zero, {-0.2, -0.1, 0.0}, 0, 0, rng);
  for (JointView& v : jointViews(other, cMo_zero, {0.1, 0.2}, 0, 0, rng)) mixed.push_back(v);
  EXPECT_THROW(fitJointAxis(mixed, 2, eMc_zero), DegenerateError);
}

TEST(JointCalibration, TheSimulatedRunFindsEachJointAndTheCalibratedJointsServoTrue) {
  // Camera 1's pan encoder reads 0.5 deg more than the joint's angle and nobody told the loop.
  std::string text = activeText();
  const std::string key = "max_velocity_deg_s: 120, encoder_noise_deg: 0.01}";
  text.replace(text.find(key), key.size(), "max_velocity_deg_s: 120, encoder_noise_deg: 0.01, zero_offset_deg: 0.5}");
  Scenario sc = loadText(text);
  runScenarioCalibration(sc);
  JointCalibrationOptions o;
  o.stations = 2;  // the run's default is 3; 2 keep the test short
  const std::vector<JointCalibrationResult> r = calibrateCameraJointsInSimulation(sc, o);
  ASSERT_EQ(r.size(), 2U);
  for (const JointCalibrationResult& j : r) {
    EXPECT_TRUE(j.fit.refined);
    EXPECT_EQ(j.fit.stations, 2);
    EXPECT_LT(j.error.direction_rad * kDegPerRad, 0.05) << "camera " << j.camera;
    EXPECT_LT(j.error.point_m * 1e3, 0.3) << "camera " << j.camera;
    EXPECT_LT(std::abs(j.zero_offset_error_rad) * kDegPerRad, 0.05) << "camera " << j.camera;
  }
  EXPECT_NEAR(r[0].fit.zero_offset_rad * kDegPerRad, 0.5, 0.05);
  applyJointCalibration(sc, r);
  const SimulationResult run = runSimulation(sc);
  ASSERT_TRUE(run.converged);
  EXPECT_LE(run.log.back().true_rotation_deg, 0.2);
  EXPECT_LE(run.log.back().true_translation_mm, 1.0);
  // A scenario without camera joints has nothing to calibrate.
  EXPECT_THROW(calibrateCameraJointsInSimulation(loadScenario(test::sourcePath("config/scenario/default.yaml"))), InputError);
}

namespace {
/// A synthetic active rig (no images): camera 1 on a pan-tilt pair, camera 2 on a pan, a 5 x 5
/// target seen exactly (plus `noise` in normalised units) from 3 stations: at each, both cameras
/// at the kinematic zero (no readings), then each joint swept alone (readings = angle + offset).
struct SyntheticRig {
  ActiveRigModel truth;
  std::vector<ActiveRigView> views;
};
SyntheticRig syntheticRig(double noise, std::uint64_t seed) {
  SyntheticRig s;
  s.truth.eMc_zero[0] = Pose(Quaternion::fromAxisAngle(Eigen::Vector3d(0.1, 1, 0.2), 0.3), Eigen::Vector3d(-0.06, 0.01, 0.10));
  s.truth.eMc_zero[1] = Pose(Quaternion::fromAxisAngle(Eigen::Vector3d(-0.1, 1, 0.1), -0.3), Eigen::Vector3d(0.06, -0.01, 0.10));
  s.truth.joints[0] = {{Eigen::Vector3d(0.02, 1, 0.01).normalized(), Eigen::Vector3d(-0.06, 0, 0.07), 0.01},
                       {Eigen::Vector3d(1, 0.03, -0.02).normalized(), Eigen::Vector3d(0, 0.02, 0.08), -0.02}};
  s.truth.joints[1] = {{Eigen::Vector3d(-0.01, 1, 0.03).normalized(), Eigen::Vector3d(0.06, 0, 0.07), 0.015}};
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Eigen::Vector3d> grid;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) grid.emplace_back(0.05 * (i - 2), 0.05 * (j - 2), 0.0);
  }
  for (int h = 0; h < 3; ++h) {
    // The target 0.5 m ahead of the hand, tilted differently at each station.
    const Pose eMo(Quaternion::fromAxisAngle(Eigen::Vector3d(1, 0.5 * h, 0), M_PI + 0.2 * (h - 1)), Eigen::Vector3d(0.01 * h, 0, 0.6));
    const auto look = [&](int camera, const Eigen::VectorXd& angles) {
      ActiveRigView v;
      v.camera = camera;
      v.station = 10 + h;
      const std::vector<ActiveRigJoint>& js = s.truth.joints[camera - 1];
      if (angles.size() > 0) {
        v.reading_rad = angles;
        for (std::size_t j = 0; j < js.size(); ++j) v.reading_rad[static_cast<Eigen::Index>(j)] += js[j].zero_offset_rad;
      }
      const Pose cMo = s.truth.eMc(camera, v.reading_rad).inverse() * eMo;
      v.cMo = cMo;
      for (const Eigen::Vector3d& X : grid) {
        const Eigen::Vector3d P = cMo.act(X);
        v.object.push_back(X);
        v.normalised.emplace_back(P.x() / P.z() + noise * n(rng), P.y() / P.z() + noise * n(rng));
      }
      s.views.push_back(v);
    };
    look(1, Eigen::VectorXd());
    look(2, Eigen::VectorXd());
    for (int c = 1; c <= 2; ++c) {
      const auto dof = static_cast<Eigen::Index>(s.truth.joints[c - 1].size());
      for (Eigen::Index j = 0; j < dof; ++j) {
        for (double deg : {-20.0, -10.0, 10.0, 20.0}) {
          Eigen::VectorXd a = Eigen::VectorXd::Zero(dof);
          a[j] = deg * kRadPerDeg;
          look(c, a);
          look(3 - c, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(s.truth.joints[2 - c].size())));  // the other camera at zero, read
        }
      }
    }
  }
  return s;
}

/// `m` with every joint's line off by ~0.5 deg and ~2 mm, and (optionally) eMc2(0) and the offsets off.
ActiveRigModel disturbed(const ActiveRigModel& m, bool zero_and_offsets) {
  ActiveRigModel d = m;
  for (auto& js : d.joints) {
    for (ActiveRigJoint& j : js) {
      j.axis_in_E = (j.axis_in_E + 0.009 * j.axis_in_E.unitOrthogonal()).normalized();
      j.point_in_E += 0.002 * j.axis_in_E.unitOrthogonal().cross(j.axis_in_E);
      if (zero_and_offsets) j.zero_offset_rad += 0.2 * kRadPerDeg;
    }
  }
  if (zero_and_offsets) d.eMc_zero[1] = Pose(Quaternion::fromRotationVector(Eigen::Vector3d(0.002, -0.001, 0.003)), Eigen::Vector3d(0.001, 0, -0.001)) * d.eMc_zero[1];
  return d;
}

void expectModel(const ActiveRigModel& got, const ActiveRigModel& want, double angle_rad, double point_m, double offset_rad) {
  for (int c = 0; c < 2; ++c) {
    ASSERT_EQ(got.joints[c].size(), want.joints[c].size());
    for (std::size_t j = 0; j < got.joints[c].size(); ++j) {
      const LineError e = lineError(got.joints[c][j].axis_in_E, got.joints[c][j].point_in_E, want.joints[c][j].axis_in_E, want.joints[c][j].point_in_E);
      EXPECT_LT(e.direction_rad, angle_rad) << "camera " << c + 1 << " joint " << j + 1;
      EXPECT_LT(e.point_m, point_m) << "camera " << c + 1 << " joint " << j + 1;
      EXPECT_NEAR(got.joints[c][j].zero_offset_rad, want.joints[c][j].zero_offset_rad, offset_rad) << "camera " << c + 1 << " joint " << j + 1;
    }
  }
}
}  // namespace

TEST(ActiveRig, RecoversEveryLineFromExactViewsAndHoldsCameraOnesFrame) {
  const SyntheticRig s = syntheticRig(0.0, 1);
  const ActiveRigModel start = disturbed(s.truth, false);
  const ActiveRigRefinement r = refineActiveRig(s.views, start);
  EXPECT_TRUE(r.converged);
  EXPECT_FALSE(r.camera2_zero_refined);
  EXPECT_FALSE(r.offsets_refined[0] || r.offsets_refined[1]);
  EXPECT_GT(r.rms_before, 1e-4);
  EXPECT_LT(r.rms_after, 1e-9);
  expectModel(r.model, s.truth, 1e-7, 1e-8, 1e-12);
  // The frame is camera 1's eMc1(0), and eMc2(0) was not asked for: both exactly as given.
  EXPECT_EQ(distance(r.model.eMc_zero[0], start.eMc_zero[0]).rotation_rad, 0.0);
  EXPECT_EQ(distance(r.model.eMc_zero[1], start.eMc_zero[1]).translation_m, 0.0);
  ASSERT_EQ(r.eMo.size(), 3U);
  EXPECT_EQ(r.eMo[0].first, 10);
  EXPECT_EQ(r.views, s.views.size());
  EXPECT_EQ(r.parameters, 6 * 3 + 4 * 3);
}

TEST(ActiveRig, WithEveryUnknownFreeFindsTheZeroPoseAndTheOffsetsToo) {
  const SyntheticRig s = syntheticRig(0.0, 2);
  ActiveRigOptions o;
  o.refine_camera2_zero = true;
  o.refine_zero_offsets = true;
  const ActiveRigRefinement r = refineActiveRig(s.views, disturbed(s.truth, true), o);
  EXPECT_TRUE(r.camera2_zero_refined);
  EXPECT_TRUE(r.offsets_refined[0] && r.offsets_refined[1]);
  EXPECT_EQ(r.parameters, 6 * 3 + 6 + 5 * 3);
  EXPECT_LT(r.rms_after, 1e-9);
  expectModel(r.model, s.truth, 1e-6, 1e-7, 1e-7);
  const PoseDistance d = distance(r.model.eMc_zero[1], s.truth.eMc_zero[1]);
  EXPECT_LT(d.rotation_rad, 1e-7);
  EXPECT_LT(d.translation_m, 1e-8);
}

TEST(ActiveRig, NoisyViewsGiveLinesAsGoodAsTheNoiseAllows) {
  // 1e-4 normalised (0.1 px at f = 1000): lines within 0.05 deg and 0.2 mm, 30x closer than the start.
  const SyntheticRig s = syntheticRig(1e-4, 3);
  const ActiveRigRefinement r = refineActiveRig(s.views, disturbed(s.truth, false));
  EXPECT_NEAR(r.rms_after, 1e-4, 2e-5);
  expectModel(r.model, s.truth, 0.05 * kRadPerDeg, 0.2e-3, 1e-12);
}

TEST(ActiveRig, RefusesBadViewsAndUnseenJoints) {
  const SyntheticRig s = syntheticRig(0.0, 4);
  const auto refuses = [&](const std::function<void(std::vector<ActiveRigView>&)>& spoil, const std::string& says) {
    std::vector<ActiveRigView> v = s.views;
    spoil(v);
    try {
      refineActiveRig(v, s.truth);
      ADD_FAILURE() << "accepted: " << says;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  refuses([](std::vector<ActiveRigView>& v) { v[3].camera = 3; }, "view 3: camera 3");
  refuses([](std::vector<ActiveRigView>& v) { v[4].reading_rad = Eigen::VectorXd::Zero(3); }, "view 4: 3 readings");
  refuses([](std::vector<ActiveRigView>& v) { v[5].normalised[2].x() = NAN; }, "view 5: point 2 is not finite");
  refuses([](std::vector<ActiveRigView>& v) { v[6].object.resize(3); }, "view 6: 3 target points");
  refuses([](std::vector<ActiveRigView>& v) { v[7].reading_rad[0] = INFINITY; }, "view 7: a reading is not finite");
  // Camera 1's tilt never turned: its line cannot be seen.
  refuses([&](std::vector<ActiveRigView>& v) {
    std::vector<ActiveRigView> kept;
    for (const ActiveRigView& w : v) {
      if (!(w.camera == 1 && w.reading_rad.size() == 2 && std::abs(w.reading_rad[1] - s.truth.joints[0][1].zero_offset_rad) > 1e-9)) kept.push_back(w);
    }
    v = kept;
  }, "camera 1 joint 2's readings span 0.000000 deg");
  EXPECT_THROW(refineActiveRig({}, s.truth), InputError);
  ActiveRigModel bad = s.truth;
  bad.joints[1][0].axis_in_E = Eigen::Vector3d::Zero();
  EXPECT_THROW(refineActiveRig(s.views, bad), InputError);
  EXPECT_THROW(bad.eMc(2, Eigen::VectorXd::Zero(2)), InputError);
}

namespace {
/// active.yaml with exact encoders: the believed joints are the true ones.
Scenario exactActive() {
  Scenario sc = loadText(activeText());
  auto a = std::make_shared<ActiveCameras>(*sc.active);
  for (CameraEncoders& e : a->encoders) e.noise_sigma_rad.setZero();
  sc.active = a;
  return sc;
}
}  // namespace

TEST(ActiveHemisphere, TheCameraJointPipelineRefusesWhatItCannotRun) {
  // calibrateActiveCamerasInSimulation (asv calibrate-sim's second half): a fixed rig has no joints
  // to calibrate, and the joint settings must be odd (the middle one is the zero).
  const Scenario fixed = loadScenario(test::sourcePath("config/scenario/default.yaml"));
  std::vector<ActiveRigView> views;
  RigCalibrationResult rig;
  paper::ActiveCalibrationOptions o;
  EXPECT_THROW(paper::calibrateActiveCamerasInSimulation(fixed, rig, o, views, nullptr), InputError);
  o.joints.settings = 4;
  EXPECT_THROW(paper::calibrateActiveCamerasInSimulation(exactActive(), rig, o, views, nullptr), InputError);
}

TEST(ActiveHemisphere, TrueJointsAndRigReconstructThePaperHemisphereExactly) {
  // Believed = true (joints, rig, readings): the composition eMci(theta) = exp(xi theta) eMci(0)
  // and c2Mc1(theta) = eMc2^-1 eMc1 must reproduce the pixels' geometry: no error at any setting.
  const paper::ReferenceSetup paper = paper::loadReferenceSetup(test::sourcePath("config/paper/reference.yaml"));
  const Scenario sc = exactActive();
  const paper::ActiveHemisphereResult r = paper::reconstructHemisphereWithCameraJoints(paper, sc, 6, 20.0, 3);
  EXPECT_EQ(r.points, 325u);
  ASSERT_EQ(r.settings.size(), 6u);
  for (const paper::JointSettingReconstruction& s : r.settings) {
    EXPECT_LT(s.max_error_m, 1e-9);
    EXPECT_LT(s.c2Mc1_error.rotation_rad, 1e-12);
    EXPECT_LE(std::abs(s.theta1_rad[0]), 20.0 * kRadPerDeg);
    EXPECT_LE(std::abs(s.theta2_rad[0]), 20.0 * kRadPerDeg);
  }
  EXPECT_GT(std::abs(r.settings[0].theta1_rad[0] - r.settings[1].theta1_rad[0]), 1e-3);  // the settings differ
}

TEST(ActiveHemisphere, ARigErrorAloneIsTheFixedRigsAndAZeroOffsetErrorShowsInC2Mc1) {
  const paper::ReferenceSetup paper = paper::loadReferenceSetup(test::sourcePath("config/paper/reference.yaml"));
  // 1. A calibration error of the rig at zero, exact joints: the joints add nothing, so at every
  //    setting the reconstruction equals the fixed rig's carrying the same error (ratio 1).
  Scenario sc = exactActive();
  sc.eMc1 = sc.eMc1_true * Pose(Quaternion::fromAxisAngle(Eigen::Vector3d(0.3, -1, 0.2).normalized(), 0.05 * kRadPerDeg), Eigen::Vector3d(2e-4, -1e-4, 3e-4));
  sc.eMc2 = sc.eMc2_true * Pose(Quaternion::fromAxisAngle(Eigen::Vector3d(1, 0.4, -0.2).normalized(), 0.03 * kRadPerDeg), Eigen::Vector3d(-1e-4, 2e-4, 1e-4));
  const paper::ActiveHemisphereResult rig = paper::reconstructHemisphereWithCameraJoints(paper, sc, 5, 20.0, 4);
  EXPECT_GT(rig.fixed.max_error_m, 1e-4);  // the error shows
  for (const paper::JointSettingReconstruction& s : rig.settings) {
    EXPECT_GT(s.max_error_m, 1e-5);
    EXPECT_NEAR(s.ratio, 1.0, 1e-6);
  }
  // 1b. The same rig error, with the joints' lines carried into {E} by the erroneous eMci(0) (as a
  //     calibration from the camera's own views finds them): the error turns with each camera. That
  //     is the `turned` comparator exactly (ratio 1), as large as the fixed rig's but in another
  //     direction, so the plain ratio moves off 1.
  Scenario seen = sc;
  auto carried = std::make_shared<ActiveCameras>(*sc.active);
  for (int c = 0; c < 2; ++c) {
    const Pose shift = (c == 0 ? sc.eMc1 : sc.eMc2) * (c == 0 ? sc.eMc1_true : sc.eMc2_true).inverse();
    for (ScrewJoint& j : carried->model_joints[c]) {
      j.axis = shift.q.rotate(j.axis);
      j.point = shift.act(j.point);
    }
  }
  seen.active = carried;
  const paper::ActiveHemisphereResult turned = paper::reconstructHemisphereWithCameraJoints(paper, seen, 5, 20.0, 4);
  double spread = 0;
  for (const paper::JointSettingReconstruction& s : turned.settings) {
    EXPECT_NEAR(s.turned_ratio, 1.0, 1e-6);
    EXPECT_NEAR(s.fixed_max_error_m, rig.settings[&s - turned.settings.data()].fixed_max_error_m, 1e-12);
    spread = std::max(spread, std::abs(s.ratio - 1.0));
  }
  EXPECT_GT(spread, 0.01);
  EXPECT_NEAR(turned.worst_turned_ratio, 1.0, 1e-6);
  // The fixed rig may be given apart from the joints' eMci(0): exact joints on an exact eMci(0),
  // against the erroneous fixed rig, have no error of their own.
  const paper::FixedRig erroneous{sc.eMc1, sc.eMc2};
  const paper::ActiveHemisphereResult apart = paper::reconstructHemisphereWithCameraJoints(paper, exactActive(), 5, 20.0, 4, &erroneous);
  EXPECT_NEAR(apart.fixed.max_error_m, rig.fixed.max_error_m, 1e-12);
  for (const paper::JointSettingReconstruction& s : apart.settings) {
    EXPECT_LT(s.max_error_m, 1e-9);
    EXPECT_GT(s.fixed_max_error_m, 1e-5);
    EXPECT_LT(s.ratio, 1e-3);
  }
  // 2. A wrong believed zero offset of camera 2's pan, the rig exact: c2Mc1 turns by that angle
  //    about the pan axis at every setting, and the fixed rig (exact) has no error at all.
  Scenario off = exactActive();
  auto a = std::make_shared<ActiveCameras>(*off.active);
  a->model_zero_offset_rad[1][0] += 0.02 * kRadPerDeg;
  off.active = a;
  const paper::ActiveHemisphereResult r = paper::reconstructHemisphereWithCameraJoints(paper, off, 5, 20.0, 5);
  EXPECT_LT(r.fixed.max_error_m, 1e-9);
  for (const paper::JointSettingReconstruction& s : r.settings) {
    EXPECT_NEAR(s.c2Mc1_error.rotation_rad, 0.02 * kRadPerDeg, 1e-9);
    EXPECT_LT(s.eMc1_error.rotation_rad, 1e-12);
    EXPECT_GT(s.max_error_m, 1e-5);
  }
}

TEST(ActiveHemisphere, RefusesAFixedRigAndNoSettings) {
  const paper::ReferenceSetup paper = paper::loadReferenceSetup(test::sourcePath("config/paper/reference.yaml"));
  const Scenario fixed = loadScenario(test::sourcePath("config/scenario/default.yaml"));
  EXPECT_THROW(paper::reconstructHemisphereWithCameraJoints(paper, fixed, 3, 10.0, 1), InputError);
  const Scenario sc = exactActive();
  EXPECT_THROW(paper::reconstructHemisphereWithCameraJoints(paper, sc, 0, 10.0, 1), InputError);
  EXPECT_THROW(paper::reconstructHemisphereWithCameraJoints(paper, sc, 3, NAN, 1), InputError);
}
