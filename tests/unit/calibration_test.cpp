// SPDX-License-Identifier: GPL-2.0-or-later
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "calibration/dataset_io.h"
#include "calibration/hand_eye.h"
#include "calibration/peers.h"
#include "calibration/second_camera.h"
#include "calibration/synthetic.h"
#include "calibration/tsai.h"
#include "geometry/error.h"
#include "paper/reference_setup.h"
#include "stereo/rig_io.h"
#include "support/handeye_data.h"
#include "support/test_util.h"
#include "geometry/visp_bridge.h"
#include <random>
#include <visp3/core/vpRotationMatrix.h>

using namespace asv;

namespace {
constexpr double kDeg = M_PI / 180.0;

paper::ReferenceSetup setup() { return paper::loadReferenceSetup(test::sourcePath("config/paper/reference.yaml")); }

struct View {
  std::vector<Eigen::Vector2d> xy, pixels;
};

View project(const CameraModel& cam, const Pose& cMo, const std::vector<Eigen::Vector3d>& grid) {
  View v;
  for (const auto& P : grid) {
    v.xy.emplace_back(P.x(), P.y());
    v.pixels.push_back(cam.project(cMo.act(P)));
  }
  return v;
}

TsaiOptions optionsFor(const CameraModel& cam) {
  TsaiOptions o;
  o.u0 = cam.u0();
  o.v0 = cam.v0();
  o.mu = cam.mu();
  return o;
}

std::string tempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}
}  // namespace

TEST(Tsai, NoiseFreeRecoveryAtThePaperStations) {
  const paper::ReferenceSetup s = setup();
  for (const Eigen::VectorXd& q : s.stations) {
    const Pose rMe = s.robot.forwardKinematics(q);
    for (int c = 0; c < 2; ++c) {
      const CameraModel& cam = c == 0 ? s.camera1 : s.camera2;
      const Pose cMo = (rMe * (c == 0 ? s.eMc1 : s.eMc2)).inverse() * s.rMo;
      const View v = project(cam, cMo, s.gridPoints());
      const TsaiResult r = calibrateTsai(v.xy, v.pixels, optionsFor(cam));
      EXPECT_NEAR(r.fx, cam.fx(), 1e-9 * cam.fx());
      EXPECT_NEAR(r.k, cam.k(), 1e-6 * std::abs(cam.k()));
      EXPECT_LT(distance(r.cMo, cMo).rotation_rad, 1e-12);
      EXPECT_LT(distance(r.cMo, cMo).translation_m, 1e-12);
      EXPECT_LT(r.rms_px, 1e-9);
      EXPECT_FALSE(r.origin_shifted);
    }
  }
}

TEST(Tsai, NoisyViewWithRefinement) {
  const paper::ReferenceSetup s = setup();
  const Pose cMo = (s.robot.forwardKinematics(s.stations[0]) * s.eMc1).inverse() * s.rMo;
  View v = project(s.camera1, cMo, s.gridPoints());
  std::mt19937_64 rng(41);
  std::normal_distribution<double> n(0.0, 0.3);
  for (auto& p : v.pixels) p += Eigen::Vector2d(n(rng), n(rng));
  TsaiOptions o = optionsFor(s.camera1);
  o.refine = true;
  const TsaiResult r = calibrateTsai(v.xy, v.pixels, o);
  EXPECT_LE(r.rms_px, r.rms_px_linear);
  EXPECT_LT(r.rms_px, 0.5);   // about the noise level: 0.3 px per axis, 0.42 px per point
  EXPECT_GT(r.rms_px, 0.3);
  EXPECT_NEAR(r.fx, s.camera1.fx(), 0.02 * s.camera1.fx());
  EXPECT_LT(distance(r.cMo, cMo).rotation_rad, 0.5 * kDeg);
}

TEST(Tsai, OriginInTheCameraXZPlaneIsHandled) {
  // t_y = 0: eq 7 divides by t_y; the solver moves the target origin (docs/math.md: swap axes).
  const CameraModel cam(900, 1.0, 320, 240, 1e-8, 640, 480);
  const Pose cMo(Quaternion::fromEulerXYZ({25 * kDeg, -10 * kDeg, 5 * kDeg}), Eigen::Vector3d(0.03, 0.0, 0.6));
  std::vector<Eigen::Vector3d> grid;
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j) grid.emplace_back(0.03 * i, 0.03 * j, 0.0);
  const View v = project(cam, cMo, grid);
  const TsaiResult r = calibrateTsai(v.xy, v.pixels, optionsFor(cam));
  EXPECT_TRUE(r.origin_shifted);
  EXPECT_LT(distance(r.cMo, cMo).translation_m, 1e-10);
  EXPECT_NEAR(r.fx, 900, 1e-6);
}

TEST(Tsai, DegenerateInputsSayWhich) {
  const CameraModel cam(900, 1.0, 320, 240, 0.0, 640, 480);
  const auto expectDegenerate = [&](const Pose& cMo, const std::vector<Eigen::Vector3d>& grid, const std::string& word) {
    const View v = project(cam, cMo, grid);
    try {
      calibrateTsai(v.xy, v.pixels, optionsFor(cam));
      ADD_FAILURE() << "accepted: " << word;
    } catch (const DegenerateError& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  };
  std::vector<Eigen::Vector3d> grid;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j) grid.emplace_back(0.03 * i, 0.03 * j, 0.0);
  const Pose tilted(Quaternion::fromEulerXYZ({30 * kDeg, 0, 0}), Eigen::Vector3d(0.02, 0.03, 0.5));
  expectDegenerate(tilted, {grid.begin(), grid.begin() + 4}, "at least 5");
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 8; ++i) line.emplace_back(0.02 * i, 0.01 * i, 0.0);
  expectDegenerate(tilted, line, "collinear");
  expectDegenerate(Pose(Quaternion::identity(), Eigen::Vector3d(0.02, 0.03, 0.5)), grid, "parallel to the image plane");
  EXPECT_THROW(calibrateTsai({{0, 0}}, {}, optionsFor(cam)), InputError);
}

TEST(HandEye, NoiseFreeRecoveryAllMethodsAndTheSingularity) {
  for (double angle : {5.0, 90.0, 170.0, 180.0}) {
    SyntheticHandEyeOptions o = defaultSyntheticOptions();
    o.eMc = syntheticEMc(angle);
    o.views = 10;
    const SyntheticHandEye d = makeSyntheticHandEye(o);
    for (HandEyeMethod m : {HandEyeMethod::Robust, HandEyeMethod::Refined}) {
      HandEyeOptions ho;
      ho.method = m;
      const HandEyeResult r = calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, ho);
      EXPECT_LT(distance(r.X, d.eMc).rotation_rad, 1e-9) << toString(m) << " " << angle;
      EXPECT_LT(distance(r.X, d.eMc).translation_m, 1e-9) << toString(m) << " " << angle;
      EXPECT_LT(distance(r.F, d.rMo).translation_m, 1e-9);
      EXPECT_LT(r.residual_translation_mm, 1e-6);
      EXPECT_EQ(r.pairs_used + r.pairs_rejected, 45);
    }
    HandEyeOptions po;
    po.method = HandEyeMethod::Paper;
    const HandEyeResult p = calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, po);
    if (angle < 175.0) {
      EXPECT_LT(distance(p.X, d.eMc).rotation_rad, 1e-9) << angle;
    } else {
      // tan(omega/2) diverges at 180 deg (docs/math.md §3): the paper's form loses the rotation.
      EXPECT_GT(distance(p.X, d.eMc).rotation_rad, 1.0 * kDeg);
    }
  }
}

TEST(HandEye, EyeToHand) {
  // Fixed camera rMc, target on the hand eMo: cMo_i = rMc^-1 rMe_i eMo.
  const SyntheticHandEye d = makeSyntheticHandEye(defaultSyntheticOptions());
  const Pose rMc(Quaternion::fromEulerXYZ({100 * kDeg, 20 * kDeg, -30 * kDeg}), Eigen::Vector3d(1.0, -0.1, 0.5));
  const Pose eMo(Quaternion::fromEulerXYZ({5 * kDeg, 3 * kDeg, 80 * kDeg}), Eigen::Vector3d(0.02, -0.005, 0.06));
  std::vector<Pose> cMo;
  for (const Pose& rMe : d.rMe_true) cMo.push_back(rMc.inverse() * rMe * eMo);
  for (HandEyeMethod m : {HandEyeMethod::Paper, HandEyeMethod::Robust, HandEyeMethod::Refined}) {
    HandEyeOptions o;
    o.method = m;
    const HandEyeResult r = calibrateHandEye(d.rMe_true, cMo, HandEyeSetup::EyeToHand, o);
    EXPECT_LT(distance(r.X, rMc).rotation_rad, 1e-9) << toString(m);
    EXPECT_LT(distance(r.X, rMc).translation_m, 1e-9) << toString(m);
    EXPECT_LT(distance(r.F, eMo).translation_m, 1e-9) << toString(m);
  }
}

TEST(HandEye, RefinedBeatsTheLinearSolutionUnderNoise) {
  // Median over seeds of the eMc error: the absolute-chain refinement must beat the linear method.
  std::vector<double> lin, ref;
  for (int seed = 0; seed < 15; ++seed) {
    SyntheticHandEyeOptions o = defaultSyntheticOptions();
    o.rotation_noise_deg = 0.2;
    o.translation_noise_mm = 0.5;
    o.seed = 500 + seed;
    const SyntheticHandEye d = makeSyntheticHandEye(o);
    HandEyeOptions ho;
    ho.method = HandEyeMethod::Robust;
    lin.push_back(distance(calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, ho).X, d.eMc).translation_m);
    ho.method = HandEyeMethod::Refined;
    const HandEyeResult r = calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, ho);
    ref.push_back(distance(r.X, d.eMc).translation_m);
    EXPECT_GT(r.iterations, 0);
    EXPECT_GT(r.rotation_noise_rad, 0.0);
  }
  std::sort(lin.begin(), lin.end());
  std::sort(ref.begin(), ref.end());
  EXPECT_LT(ref[7], lin[7]);
}

TEST(HandEye, EstimatedNoiseLevelsRecoverTheGeneratingOnes) {
  // Noise drawn here, independently of the synthetic generator: rotation sigma_h on the hand
  // (right-multiplied on rMe, so lever-armed into the chain's translation), sigma_r on the target
  // in the camera (right-multiplied on cMo), translation sigma_t on each. The model's levels are
  // then s_h = sigma_h^2, s_r = sigma_r^2, s_t = 2 sigma_t^2. Two different splits, 40 views,
  // medians over 15 seeds within 10%.
  struct Case {
    double hand_deg, target_deg, t_mm;
  };
  for (const Case c : {Case{0.3, 0.05, 0.2}, Case{0.1, 0.3, 0.5}}) {
    std::vector<double> sh, sr, st;
    for (int seed = 0; seed < 15; ++seed) {
      SyntheticHandEyeOptions o = defaultSyntheticOptions();
      o.views = 40;
      o.seed = 900 + seed;
      const SyntheticHandEye d = makeSyntheticHandEye(o);  // noise-free: rMe_true, cMo_true
      std::mt19937_64 rng(77 + seed);
      std::normal_distribution<double> g(0.0, 1.0);
      const auto noise = [&](double sigma) -> Eigen::Vector3d {
        const double x = g(rng), y = g(rng), z = g(rng);
        return Eigen::Vector3d(x, y, z) * sigma;
      };
      std::vector<Pose> rMe, cMo;
      for (std::size_t i = 0; i < d.rMe_true.size(); ++i) {
        const Pose& a = d.rMe_true[i];
        const Pose& b = d.cMo_true[i];
        rMe.emplace_back(a.q * Quaternion::fromRotationVector(noise(c.hand_deg * M_PI / 180)), a.t + noise(c.t_mm * 1e-3));
        cMo.emplace_back(b.q * Quaternion::fromRotationVector(noise(c.target_deg * M_PI / 180)), b.t + noise(c.t_mm * 1e-3));
      }
      const HandEyeResult r = calibrateHandEye(rMe, cMo, HandEyeSetup::EyeInHand, HandEyeOptions{});
      sh.push_back(r.hand_rotation_noise_rad * 180 / M_PI);
      sr.push_back(r.rotation_noise_rad * 180 / M_PI);
      st.push_back(r.translation_noise_m * 1e3);
    }
    for (auto* v : {&sh, &sr, &st}) std::sort(v->begin(), v->end());
    EXPECT_NEAR(sh[7], c.hand_deg, 0.1 * c.hand_deg) << "hand rotation noise, case " << c.hand_deg;
    EXPECT_NEAR(sr[7], c.target_deg, 0.1 * c.target_deg) << "target rotation noise, case " << c.hand_deg;
    EXPECT_NEAR(st[7], std::sqrt(2.0) * c.t_mm, 0.1 * std::sqrt(2.0) * c.t_mm) << "translation noise, case " << c.hand_deg;
  }
}

TEST(HandEye, UncertaintyCoversTheTrueError) {
  // The reported 1-sigma of eMc and rMo against the true error over seeded synthetic sets with
  // known noise (0.2 deg / 0.5 mm on every rMe and cMo): per axis, |error| <= 1 sigma about 68% of
  // the time and <= 2 sigma about 95%.
  for (int views : {5, 10, 20, 50}) {
    int in1 = 0, in2 = 0, total = 0;
    for (int seed = 0; seed < 60; ++seed) {
      SyntheticHandEyeOptions o = defaultSyntheticOptions();
      o.views = views;
      o.rotation_noise_deg = 0.2;
      o.translation_noise_mm = 0.5;
      o.seed = 5000 + static_cast<std::uint64_t>(seed);
      const SyntheticHandEye d = makeSyntheticHandEye(o);
      const HandEyeResult r = calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand);
      ASSERT_TRUE(r.uncertainty.has_value());
      const HandEyeUncertainty& u = *r.uncertainty;
      // Errors in the axes the sigmas are given in: theta-u of X_true^-1 X, translation in the parent frame.
      const Eigen::Vector3d eX_rot = (d.eMc.q.conjugate() * r.X.q).toRotationVector() * 180 / M_PI;
      const Eigen::Vector3d eX_t = (r.X.t - d.eMc.t) * 1e3;
      const Eigen::Vector3d eF_rot = (d.rMo.q.conjugate() * r.F.q).toRotationVector() * 180 / M_PI;
      const Eigen::Vector3d eF_t = (r.F.t - d.rMo.t) * 1e3;
      for (const auto& [e, sigma] : {std::pair{eX_rot, u.X_rotation_deg}, std::pair{eX_t, u.X_translation_mm},
                                     std::pair{eF_rot, u.F_rotation_deg}, std::pair{eF_t, u.F_translation_mm}}) {
        for (int k = 0; k < 3; ++k) {
          ASSERT_GT(sigma[k], 0.0);
          in1 += std::abs(e[k]) <= sigma[k];
          in2 += std::abs(e[k]) <= 2 * sigma[k];
          ++total;
        }
      }
    }
    const double c1 = double(in1) / total, c2 = double(in2) / total;
    std::cout << "views " << views << ": inside 1 sigma " << 100 * c1 << "%, inside 2 sigma " << 100 * c2 << "% of " << total << "\n";
    EXPECT_GT(c1, 0.55) << views << " views";
    EXPECT_LT(c1, 0.80) << views << " views";
    EXPECT_GT(c2, 0.85) << views << " views";
    EXPECT_LT(c2, 0.99) << views << " views";
  }
}

TEST(HandEye, UncertaintyNamesADirectionTheMotionsBarelyExcite) {
  // Every motion rotates mostly about the camera's z axis (at most 2 deg about anything else):
  // eMc's translation along that axis is barely determined, and the result says so.
  const test::OneAxisMotions one = test::oneAxisMotions(3);
  const Pose& eMc = one.eMc;
  const std::vector<Pose>&rMe = one.rMe, &cMo = one.cMo;
  const HandEyeResult r = calibrateHandEye(rMe, cMo, HandEyeSetup::EyeInHand);
  ASSERT_TRUE(r.uncertainty.has_value());
  const HandEyeUncertainty& un = *r.uncertainty;
  ASSERT_FALSE(un.warnings.empty());
  EXPECT_NE(un.warnings.front().find("eMc translation"), std::string::npos) << un.warnings.front();
  // The camera's z axis in {E}: eMc's third column.
  const Eigen::Vector3d z_e = eMc.rotation().col(2);
  std::cout << un.warnings.front() << "\n";
  const Eigen::Vector3d s = un.X_translation_mm;
  EXPECT_GT(std::abs(z_e.dot(s.normalized())), 0.9) << s.transpose();
  // A well-spread set warns of nothing.
  SyntheticHandEyeOptions o = defaultSyntheticOptions();
  o.rotation_noise_deg = 0.2;
  o.translation_noise_mm = 0.5;
  const SyntheticHandEye d = makeSyntheticHandEye(o);
  const HandEyeResult good = calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand);
  ASSERT_TRUE(good.uncertainty.has_value());
  EXPECT_TRUE(good.uncertainty->warnings.empty()) << good.uncertainty->warnings.front();
  // No noise levels, no uncertainty: the linear methods.
  HandEyeOptions robust;
  robust.method = HandEyeMethod::Robust;
  EXPECT_FALSE(calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, robust).uncertainty.has_value());
}

TEST(HandEye, DegenerateMotionsAreExplained) {
  SyntheticHandEyeOptions o = defaultSyntheticOptions();
  const SyntheticHandEye d = makeSyntheticHandEye(o);
  // Parallel axes: every view rotates about the same axis z of the hand.
  std::vector<Pose> rMe, cMo;
  for (int i = 0; i < 6; ++i) {
    const Pose r(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitZ(), 0.3 * i), Eigen::Vector3d(0.5, 0.01 * i, 0.3));
    rMe.push_back(r);
    cMo.push_back((r * d.eMc).inverse() * d.rMo);
  }
  try {
    calibrateHandEye(rMe, cMo, HandEyeSetup::EyeInHand);
    FAIL() << "parallel axes accepted";
  } catch (const DegenerateError& e) {
    EXPECT_NE(std::string(e.what()).find("parallel"), std::string::npos) << e.what();
  }
  // Pure translations: every pair is rejected.
  rMe.clear();
  cMo.clear();
  for (int i = 0; i < 5; ++i) {
    const Pose r(Quaternion::identity(), Eigen::Vector3d(0.5 + 0.02 * i, 0.01 * i, 0.3));
    rMe.push_back(r);
    cMo.push_back((r * d.eMc).inverse() * d.rMo);
  }
  EXPECT_THROW(calibrateHandEye(rMe, cMo, HandEyeSetup::EyeInHand), DegenerateError);
  EXPECT_THROW(calibrateHandEye({d.rMe[0], d.rMe[1]}, {d.cMo[0], d.cMo[1]}, HandEyeSetup::EyeInHand), DegenerateError);
  EXPECT_THROW(calibrateHandEye({}, {}, HandEyeSetup::EyeInHand), InputError);
  EXPECT_THROW(calibrateHandEye(d.rMe, {d.cMo[0]}, HandEyeSetup::EyeInHand), InputError);
}

TEST(HandEye, ChordalMeanIsViSPsRotationMean) {
  // Our Eigen version of the mean the residual uses, against vpRotationMatrix::mean itself, and
  // against its definition: no rotation is nearer (Frobenius) to the mean matrix, i.e. none has a
  // larger trace(R^T M). For rotations spread over the whole group ViSP 3.5 can return a
  // reflection (det -1); ours stays a rotation.
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  int visp_reflections = 0;
  for (double spread : {1e-3, 0.05, 0.5, 2.0}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Quaternion centre = Quaternion::fromRotationVector(Eigen::Vector3d(g(rng), g(rng), g(rng)));
      std::vector<Pose> poses;
      std::vector<vpHomogeneousMatrix> visp_poses;
      Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
      for (int i = 0; i < 3 + trial; ++i) {
        const Eigen::Vector3d w = spread * Eigen::Vector3d(g(rng), g(rng), g(rng));
        poses.emplace_back(centre * Quaternion::fromRotationVector(w), Eigen::Vector3d(g(rng), g(rng), g(rng)));
        visp_poses.push_back(visp::toVisp(poses.back()));
        M += poses.back().rotation();
      }
      const Quaternion ours = chordalMeanRotation(poses);
      const double best = (ours.toRotationMatrix().transpose() * M).trace();
      for (int k = 0; k < 50; ++k) {
        const Quaternion other = ours * Quaternion::fromRotationVector(0.05 * Eigen::Vector3d(g(rng), g(rng), g(rng)));
        EXPECT_LE((other.toRotationMatrix().transpose() * M).trace(), best + 1e-12);
      }
      const Eigen::Matrix3d R = visp::toEigen(vpRotationMatrix::mean(visp_poses));
      if (R.determinant() < 0) {
        ++visp_reflections;
        EXPECT_GE(spread, 0.5) << "ViSP returned a reflection for a tight cluster";
        continue;
      }
      EXPECT_LT(angularDistance(ours, Quaternion::fromRotationMatrix(R)), 1e-9) << "spread " << spread << " trial " << trial;
    }
  }
  EXPECT_LT(visp_reflections, 20);
}

TEST(HandEye, PandaRealDataAgainstViSPAndOpenCV) {
  const std::string dir = test::datasetPath("visp-3.5-panda-poses/");
  const PosePairs pairs = readPosePairs(dir + "pose_fPe_%d.yaml", dir + "pose_cPo_%d.yaml");
  ASSERT_EQ(pairs.indices.size(), 8u);
  // ViSP in the same run reproduces its printed v3.5 result.
  const peers::PeerResult visp = peers::solve(peers::Peer::Visp, pairs.rMe, pairs.cMo, HandEyeSetup::EyeInHand);
  ASSERT_TRUE(visp.ok);
  EXPECT_LT((visp.X.t - Eigen::Vector3d(0.05346, -0.00952, -0.04510)).norm(), 2e-5);
  EXPECT_LT((visp.X.q.toRotationVector() - Eigen::Vector3d(-0.0235, -0.0794, 1.5746)).norm(), 2e-4);
  HandEyeResult visp_res;
  computeChainResidual(pairs.rMe, visp.X, pairs.cMo, visp_res);
  EXPECT_NEAR(visp_res.residual_rotation_deg, 0.4185, 5e-4);
  EXPECT_NEAR(visp_res.residual_translation_mm, 2.762, 5e-3);
  double cv_best_t = INFINITY;
  for (peers::Peer p : peers::allPeers()) {
    if (p == peers::Peer::Visp) continue;
    const peers::PeerResult r = peers::solve(p, pairs.rMe, pairs.cMo, HandEyeSetup::EyeInHand);
    HandEyeResult res;
    computeChainResidual(pairs.rMe, r.X, pairs.cMo, res);
    cv_best_t = std::min(cv_best_t, res.residual_translation_mm);
  }
  // asv refined (default noise model): translation spread below ViSP's (it is 0.007 mm above
  // OpenCV's best here, docs/benchmarks.md); with the isotropic noise model (which minimises the
  // spread itself) the rotation below ViSP's and the translation below OpenCV's best.
  const HandEyeResult asv_auto = calibrateHandEye(pairs.rMe, pairs.cMo, HandEyeSetup::EyeInHand);
  EXPECT_LT(asv_auto.residual_translation_mm, visp_res.residual_translation_mm);
  HandEyeOptions iso;
  iso.noise_model = HandEyeNoiseModel::Isotropic;
  const HandEyeResult asv_iso = calibrateHandEye(pairs.rMe, pairs.cMo, HandEyeSetup::EyeInHand, iso);
  EXPECT_LT(asv_iso.residual_rotation_deg, visp_res.residual_rotation_deg);
  EXPECT_LT(asv_iso.residual_translation_mm, cv_best_t);
  // Rotation first: ViSP's rotation residual at its smallest (OpenCV's best rotation, to 1e-9 deg),
  // then a translation residual below ViSP's and OpenCV's best.
  double cv_best_r = INFINITY;
  for (peers::Peer p : peers::allPeers()) {
    if (p == peers::Peer::Visp) continue;
    HandEyeResult res;
    computeChainResidual(pairs.rMe, peers::solve(p, pairs.rMe, pairs.cMo, HandEyeSetup::EyeInHand).X, pairs.cMo, res);
    cv_best_r = std::min(cv_best_r, res.residual_rotation_deg);
  }
  HandEyeOptions rf;
  rf.noise_model = HandEyeNoiseModel::RotationFirst;
  const HandEyeResult asv_rf = calibrateHandEye(pairs.rMe, pairs.cMo, HandEyeSetup::EyeInHand, rf);
  EXPECT_LE(asv_rf.residual_rotation_deg, cv_best_r + 1e-9);
  EXPECT_LT(asv_rf.residual_rotation_deg, visp_res.residual_rotation_deg);
  EXPECT_LT(asv_rf.residual_translation_mm, cv_best_t);
  EXPECT_LT(asv_rf.residual_translation_mm, visp_res.residual_translation_mm);
  // And they agree with ViSP's eMc to about the data's noise.
  EXPECT_LT(distance(asv_auto.X, visp.X).translation_m, 3e-3);
  EXPECT_LT(distance(asv_auto.X, visp.X).rotation_rad, 0.3 * kDeg);
}

TEST(DatasetIo, PosePairsWithGapsAndBadFiles) {
  const std::string dir = tempDir("asv_dataset_test");
  const Pose p(Quaternion::fromEulerXYZ({0.1, 0.2, 0.3}), Eigen::Vector3d(0.1, -0.2, 0.3));
  for (int i : {1, 2, 4, 5}) writeVispPoseYaml(dir + "/pose_fPe_" + std::to_string(i) + ".yaml", p);
  for (int i : {1, 2, 3, 5}) writeVispPoseYaml(dir + "/pose_cPo_" + std::to_string(i) + ".yaml", p.inverse());
  const PosePairs pairs = readPosePairs(dir + "/pose_fPe_%d.yaml", dir + "/pose_cPo_%d.yaml");
  EXPECT_EQ(pairs.indices, (std::vector<int>{1, 2, 5}));
  EXPECT_EQ(pairs.only_first, (std::vector<int>{4}));
  EXPECT_EQ(pairs.only_second, (std::vector<int>{3}));
  EXPECT_LT(distance(pairs.rMe[0], p).rotation_rad, 1e-15);
  // ViSP's own file reads back as ViSP wrote it.
  const Pose v = readVispPoseYaml(test::datasetPath("visp-3.5-panda-poses/pose_fPe_1.yaml"));
  EXPECT_NEAR(v.t.x(), 0.400422, 1e-12);
  const auto bad = [&](const std::string& name, const std::string& text, const std::string& word) {
    const std::string f = dir + "/" + name;
    std::ofstream(f) << text;
    try {
      readVispPoseYaml(f);
      ADD_FAILURE() << name << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  bad("empty.yaml", "", "empty");
  bad("mm.yaml", "rows: 6\ncols: 1\ndata:\n  - [400]\n  - [20]\n  - [300]\n  - [0]\n  - [0]\n  - [0]\n", "millimetres");
  bad("deg.yaml", "rows: 6\ncols: 1\ndata:\n  - [0.4]\n  - [0.2]\n  - [0.3]\n  - [90]\n  - [0]\n  - [0]\n", "degrees");
  bad("nan.yaml", "rows: 6\ncols: 1\ndata:\n  - [.nan]\n  - [0.2]\n  - [0.3]\n  - [0]\n  - [0]\n  - [0]\n", "finite");
  bad("short.yaml", "rows: 6\ncols: 1\ndata:\n  - [0.4]\n  - [0.2]\n", "6 values");
  bad("garbled.yaml", "rows: 6\ncols: [1\n", "YAML");
  EXPECT_THROW(readVispPoseYaml(dir + "/missing.yaml"), InputError);
  EXPECT_THROW(readPosePairs(dir + "/pose_fPe.yaml", dir + "/pose_cPo_%d.yaml"), InputError);
  EXPECT_THROW(readPosePairs(dir + "/nothing_%d.yaml", dir + "/pose_cPo_%d.yaml"), InputError);
}

TEST(SecondCamera, Eq18FromOneViewAndAveraged) {
  const paper::ReferenceSetup s = setup();
  std::vector<Pose> c1Mo, c2Mo;
  for (const Eigen::VectorXd& q : s.stations) {
    const Pose rMe = s.robot.forwardKinematics(q);
    c1Mo.push_back((rMe * s.eMc1).inverse() * s.rMo);
    c2Mo.push_back((rMe * s.eMc2).inverse() * s.rMo);
  }
  const SecondCameraResult one = calibrateSecondCamera(s.eMc1, {c1Mo[0]}, {c2Mo[0]});
  EXPECT_LT(distance(one.eMc2, s.eMc2).translation_m, 1e-14);
  EXPECT_LT(distance(one.c2Mc1, s.c2Mc1()).rotation_rad, 1e-14);
  // Noisy target poses: the average over 4 views is closer than a single view, on average.
  std::mt19937_64 rng(43);
  double single = 0, averaged = 0;
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Pose> n1, n2;
    for (std::size_t i = 0; i < c1Mo.size(); ++i) {
      n1.push_back(Pose((c1Mo[i].q * Quaternion::fromRotationVector(1e-3 * test::randomUnitVector(rng))).normalized(), c1Mo[i].t));
      n2.push_back(Pose((c2Mo[i].q * Quaternion::fromRotationVector(1e-3 * test::randomUnitVector(rng))).normalized(), c2Mo[i].t));
    }
    single += distance(calibrateSecondCamera(s.eMc1, {n1[0]}, {n2[0]}).c2Mc1, s.c2Mc1()).rotation_rad;
    averaged += distance(calibrateSecondCamera(s.eMc1, n1, n2).c2Mc1, s.c2Mc1()).rotation_rad;
  }
  EXPECT_LT(averaged, 0.75 * single);
  const RigFile rig = makeRigFile(s.camera1, s.camera2, s.eMc1, one.eMc2);
  EXPECT_LT(distance(rig.rig.c2Mc1(), s.c2Mc1()).translation_m, 1e-14);
  EXPECT_THROW(calibrateSecondCamera(s.eMc1, {}, {}), InputError);
}
