// SPDX-License-Identifier: GPL-2.0-or-later
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>

#include "geometry/error.h"
#include "stereo/batch.h"
#include "stereo/general_solution.h"
#include "stereo/rig_io.h"
#include "support/test_util.h"

using namespace asv;

namespace {
constexpr double kDeg = M_PI / 180.0;

/// A rig with different focal lengths and non-parallel optical axes (5-30 deg apart).
StereoRig randomRig(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> f(500, 1500), mu(0.9, 1.1), k(-2e-8, 2e-8), ang(5 * kDeg, 30 * kDeg), b(0.05, 0.3);
  const CameraModel c1(f(rng), mu(rng), 640, 512, k(rng), 1280, 1024);
  const CameraModel c2(f(rng), mu(rng), 600, 480, k(rng), 1280, 1024);
  const Quaternion q = Quaternion::fromAxisAngle(test::randomUnitVector(rng), ang(rng));
  return StereoRig(c1, c2, Pose(q, b(rng) * test::randomUnitVector(rng)));
}

struct Sample {
  Eigen::Vector3d P_c1;
  Eigen::Vector2d uv1, uv2;
};

/// Points in front of both cameras, inside camera 1's image.
std::vector<Sample> visiblePoints(const StereoRig& rig, std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> depth(0.3, 3.0), u(0.0, 1.0);
  std::vector<Sample> out;
  while (static_cast<int>(out.size()) < n) {
    const double z = depth(rng);
    const Eigen::Vector2d uv1(u(rng) * rig.camera1().width(), u(rng) * rig.camera1().height());
    const Eigen::Vector2d ray = rig.camera1().undistortToNormalized(uv1);
    const Eigen::Vector3d P(ray.x() * z, ray.y() * z, z);
    Eigen::Vector2d uv2;
    if (!rig.camera2().project(rig.c2Mc1().act(P), uv2)) continue;
    out.push_back({P, rig.camera1().project(P), uv2});
  }
  return out;
}

double relError(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (a - b).norm() / b.norm(); }

/// A point of C1 on the singular plane t_x y_c2 = t_y x_c2 (docs/math.md §5), offset by `off` (m) across it.
Eigen::Vector3d pointNearSingularPlane(const StereoRig& rig, double lambda, double z_c2, double off) {
  const Eigen::Vector3d t = rig.c2Mc1().t;
  const Eigen::Vector3d across = Eigen::Vector3d(-t.y(), t.x(), 0).normalized();
  const Eigen::Vector3d P_c2 = Eigen::Vector3d(lambda * t.x(), lambda * t.y(), z_c2) + off * across;
  return rig.c2Mc1().inverse().act(P_c2);
}

/// Gauss-Newton on the 3D point minimising the reprojection error in the measured (distorted)
/// pixels of both cameras: an independent formulation of the optimal triangulation.
Eigen::Vector3d gaussNewtonTriangulation(const StereoRig& rig, const Eigen::Vector2d& uv1, const Eigen::Vector2d& uv2,
                                         Eigen::Vector3d P) {
  const auto residuals = [&](const Eigen::Vector3d& X) {
    Eigen::Matrix<double, 4, 1> r;
    r << rig.camera1().project(X) - uv1, rig.camera2().project(rig.c2Mc1().act(X)) - uv2;
    return r;
  };
  for (int it = 0; it < 50; ++it) {
    Eigen::Matrix<double, 4, 3> J;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d h = Eigen::Vector3d::Zero();
      h[k] = 1e-7 * std::max(1.0, P.norm());
      J.col(k) = (residuals(P + h) - residuals(P - h)) / (2 * h[k]);
    }
    const Eigen::Vector3d step = (J.transpose() * J).ldlt().solve(-J.transpose() * residuals(P));
    P += step;
    if (step.norm() < 1e-15 * P.norm()) break;
  }
  return P;
}
}  // namespace

TEST(Stereo, ExactRecoveryOnGeneralRigs) {
  std::mt19937_64 rng(31);
  for (int r = 0; r < 20; ++r) {
    const StereoRig rig = randomRig(rng);
    for (const Sample& s : visiblePoints(rig, rng, 200)) {
      for (StereoMethod m : {StereoMethod::Lsq, StereoMethod::Optimal, StereoMethod::Auto}) {
        const StereoPoint p = reconstruct(rig, s.uv1, s.uv2, {m});
        EXPECT_LE(relError(p.P_c1, s.P_c1), 1e-9) << toString(m);
        EXPECT_TRUE(p.status == PointStatus::Ok || p.status == PointStatus::NearSingular) << toString(p.status);
      }
      const StereoPoint paper = reconstruct(rig, s.uv1, s.uv2, {StereoMethod::Paper});
      EXPECT_NEAR(paper.a / (paper.b - paper.c), paper.P_c1.z(), 1e-12 * paper.P_c1.z());  // eq 21 as exposed
      if (paper.conditioning > 1e-3) {
        EXPECT_LE(relError(paper.P_c1, s.P_c1), 1e-9);
      }
    }
  }
}

TEST(Stereo, NoiseFreeAgreementWithOpenCvTriangulatePoints) {
  std::mt19937_64 rng(32);
  const StereoRig rig = randomRig(rng);
  const std::vector<Sample> pts = visiblePoints(rig, rng, 500);
  const auto K = [](const CameraModel& c) -> cv::Mat {
    return cv::Mat((cv::Mat_<double>(3, 3) << c.fx(), 0, c.u0(), 0, c.fy(), c.v0(), 0, 0, 1));
  };
  const Eigen::Matrix3d R = rig.c2Mc1().rotation();
  const Eigen::Vector3d t = rig.c2Mc1().t;
  cv::Mat Rt2 = cv::Mat((cv::Mat_<double>(3, 4) << R(0, 0), R(0, 1), R(0, 2), t.x(), R(1, 0), R(1, 1), R(1, 2), t.y(), R(2, 0),
                 R(2, 1), R(2, 2), t.z()));
  cv::Mat P1 = K(rig.camera1()) * cv::Mat::eye(3, 4, CV_64F), P2 = K(rig.camera2()) * Rt2;
  cv::Mat x1(2, static_cast<int>(pts.size()), CV_64F), x2(2, static_cast<int>(pts.size()), CV_64F);
  for (int i = 0; i < x1.cols; ++i) {
    // OpenCV has no model of the paper's k: give it undistorted pixels.
    const auto und = [](const CameraModel& c, const Eigen::Vector2d& uv) {
      const Eigen::Vector2d n = c.undistortToNormalized(uv);
      return Eigen::Vector2d(c.u0() + c.fx() * n.x(), c.v0() + c.fy() * n.y());
    };
    const Eigen::Vector2d a = und(rig.camera1(), pts[i].uv1), b = und(rig.camera2(), pts[i].uv2);
    x1.at<double>(0, i) = a.x(); x1.at<double>(1, i) = a.y();
    x2.at<double>(0, i) = b.x(); x2.at<double>(1, i) = b.y();
  }
  cv::Mat X;
  cv::triangulatePoints(P1, P2, x1, x2, X);
  for (int i = 0; i < x1.cols; ++i) {
    const Eigen::Vector3d cvP(X.at<double>(0, i) / X.at<double>(3, i), X.at<double>(1, i) / X.at<double>(3, i),
                              X.at<double>(2, i) / X.at<double>(3, i));
    const StereoPoint p = reconstruct(rig, pts[i].uv1, pts[i].uv2, {StereoMethod::Auto});
    EXPECT_LE(relError(p.P_c1, cvP), 1e-9);
  }
}

TEST(Stereo, SingularPlaneIsFlaggedAndLsqStaysExact) {
  std::mt19937_64 rng(33);
  const StereoRig rig = randomRig(rng);
  int tested = 0;
  for (double lambda : {-2.0, -0.5, 0.5, 2.0}) {
    for (double z : {0.5, 1.0, 2.0}) {
      const Eigen::Vector3d P = pointNearSingularPlane(rig, lambda, z, 0.0);
      Eigen::Vector2d uv1, uv2;
      if (!rig.camera1().project(P, uv1) || !rig.camera2().project(rig.c2Mc1().act(P), uv2)) continue;
      ++tested;
      const StereoPoint paper = reconstruct(rig, uv1, uv2, {StereoMethod::Paper});
      EXPECT_EQ(paper.status, PointStatus::NearSingular);
      EXPECT_LT(paper.conditioning, 1e-6);
      // On the plane a and b - c vanish together (0/0), relative to their terms.
      EXPECT_LT(std::abs(paper.a), 1e-9 * (std::abs(paper.b) + std::abs(paper.c) + 1.0));
      EXPECT_LT(std::abs(paper.b - paper.c), 1e-9 * (std::abs(paper.b) + std::abs(paper.c)));
      for (StereoMethod m : {StereoMethod::Lsq, StereoMethod::Optimal, StereoMethod::Auto}) {
        const StereoPoint p = reconstruct(rig, uv1, uv2, {m});
        EXPECT_LE(relError(p.P_c1, P), 1e-9) << toString(m);
      }
      EXPECT_EQ(reconstruct(rig, uv1, uv2, {StereoMethod::Auto}).method, StereoMethod::Lsq);
    }
  }
  EXPECT_GE(tested, 6);
}

TEST(Stereo, AutoStaysBoundedWhereEq21BlowsUp) {
  // Pixels from the true rig, reconstruction with c2Mc1 rotated by 0.3 deg (docs/math.md §5: an error
  // in R moves the zero of b - c away from the zero of a).
  std::mt19937_64 rng(34);
  const StereoRig truth = randomRig(rng);
  const Pose wrong(Quaternion::fromAxisAngle(test::randomUnitVector(rng), 0.3 * kDeg) * truth.c2Mc1().q, truth.c2Mc1().t);
  const StereoRig rig(truth.camera1(), truth.camera2(), wrong);
  double paper_max = 0, auto_max = 0, auto_generic_max = 0;
  std::uniform_real_distribution<double> off(-0.01, 0.01), lam(-3, 3), z(0.5, 2.0);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d P = pointNearSingularPlane(truth, lam(rng), z(rng), off(rng));
    Eigen::Vector2d uv1, uv2;
    if (!truth.camera1().project(P, uv1) || !truth.camera2().project(truth.c2Mc1().act(P), uv2)) continue;
    paper_max = std::max(paper_max, relError(reconstruct(rig, uv1, uv2, {StereoMethod::Paper}).P_c1, P));
    auto_max = std::max(auto_max, relError(reconstruct(rig, uv1, uv2, {StereoMethod::Auto}).P_c1, P));
  }
  for (const Sample& s : visiblePoints(truth, rng, 2000)) {
    auto_generic_max = std::max(auto_generic_max, relError(reconstruct(rig, s.uv1, s.uv2, {StereoMethod::Auto}).P_c1, s.P_c1));
  }
  // Near the plane auto is no worse than it is anywhere else; eq 21 is far worse.
  EXPECT_LE(auto_max, 1.5 * auto_generic_max) << auto_max << " vs " << auto_generic_max;
  EXPECT_GT(paper_max, 20 * auto_max) << paper_max << " vs " << auto_max;
}

TEST(Stereo, OptimalMatchesIndependentGaussNewton) {
  // The noise is added to the distorted pixels; Optimal corrects in the metric that noise takes
  // after undistortion (to first order, with Lindstrom's two iterations), so it lands close to the
  // distorted-pixel ML estimate: much closer than the reprojection error's own scale (Lsq).
  std::mt19937_64 rng(35);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::vector<double> opt_err, lsq_err;
  for (int r = 0; r < 5; ++r) {
    const StereoRig rig = randomRig(rng);
    for (const Sample& s : visiblePoints(rig, rng, 100)) {
      const Eigen::Vector2d uv1 = s.uv1 + Eigen::Vector2d(noise(rng), noise(rng));
      const Eigen::Vector2d uv2 = s.uv2 + Eigen::Vector2d(noise(rng), noise(rng));
      const Eigen::Vector3d gn = gaussNewtonTriangulation(rig, uv1, uv2, s.P_c1);
      opt_err.push_back(relError(reconstruct(rig, uv1, uv2, {StereoMethod::Optimal}).P_c1, gn));
      lsq_err.push_back(relError(reconstruct(rig, uv1, uv2, {StereoMethod::Lsq}).P_c1, gn));
    }
  }
  std::sort(opt_err.begin(), opt_err.end());
  std::sort(lsq_err.begin(), lsq_err.end());
  EXPECT_LE(opt_err[opt_err.size() / 2], 1e-7);
  EXPECT_LE(opt_err.back(), 5e-6);
  EXPECT_LE(opt_err[opt_err.size() / 2], 1e-3 * lsq_err[lsq_err.size() / 2]);
}

TEST(Stereo, StatusForParallelRaysPointsBehindAndBadPixels) {
  const CameraModel cam(800, 1.0, 320, 240, 0.0, 640, 480);
  const StereoRig rig(cam, cam, Pose(Quaternion::identity(), Eigen::Vector3d(-0.1, 0, 0)));
  // Same pixel in two parallel cameras: rays parallel (point at infinity).
  EXPECT_EQ(reconstruct(rig, {400, 300}, {400, 300}).status, PointStatus::RaysParallel);
  // A point behind both cameras, "projected" by the pinhole formula with z < 0.
  const Eigen::Vector3d P(0.2, 0.1, -2.0), P2 = rig.c2Mc1().act(P);
  const Eigen::Vector2d uv1(320 + 800 * P.x() / P.z(), 240 + 800 * P.y() / P.z());
  const Eigen::Vector2d uv2(320 + 800 * P2.x() / P2.z(), 240 + 800 * P2.y() / P2.z());
  for (StereoMethod m : {StereoMethod::Paper, StereoMethod::Lsq, StereoMethod::Optimal, StereoMethod::Auto}) {
    EXPECT_EQ(reconstruct(rig, uv1, uv2, {m}).status, PointStatus::BehindCamera) << toString(m);
  }
  const CameraModel strong(800, 1.0, 320, 240, 1e-6, 640, 480);
  const StereoRig rig2(strong, cam, rig.c2Mc1());
  EXPECT_EQ(reconstruct(rig2, {320 + 1500, 240}, {400, 240}).status, PointStatus::OutsideDistortion);
  EXPECT_THROW(reconstruct(rig, {NAN, 1}, {1, 1}), InputError);
  EXPECT_THROW(StereoRig(cam, cam, Pose()), DegenerateError);
  EXPECT_THROW(parseStereoMethod("dlt"), InputError);
}

TEST(StereoBatch, MatchesScalarAndThreadsAgree) {
  std::mt19937_64 rng(36);
  const StereoRig rig = randomRig(rng);
  const std::vector<Sample> pts = visiblePoints(rig, rng, 10000);
  const std::size_t n = pts.size() + 1;
  std::vector<double> u1(n), v1(n), u2(n), v2(n);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    u1[i] = pts[i].uv1.x(); v1[i] = pts[i].uv1.y(); u2[i] = pts[i].uv2.x(); v2[i] = pts[i].uv2.y();
  }
  u1[n - 1] = NAN;  // the last point is invalid: flagged, never thrown
  v1[n - 1] = v2[n - 1] = u2[n - 1] = 100.0;
  for (StereoMethod m : {StereoMethod::Paper, StereoMethod::Lsq, StereoMethod::Optimal, StereoMethod::Auto}) {
    std::vector<double> x(n), y(n), z(n), x2(n), y2(n), z2(n), cond(n);
    std::vector<std::uint8_t> st(n);
    BatchOptions opt;
    opt.stereo.method = m;
    reconstructBatch(rig, {u1.data(), v1.data(), u2.data(), v2.data(), n}, {x.data(), y.data(), z.data(), st.data(), cond.data()}, opt);
    opt.threads = 2;
    reconstructBatch(rig, {u1.data(), v1.data(), u2.data(), v2.data(), n}, {x2.data(), y2.data(), z2.data()}, opt);
    EXPECT_EQ(st[n - 1], std::uint8_t(PointStatus::InvalidInput));
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const StereoPoint p = reconstruct(rig, pts[i].uv1, pts[i].uv2, {m});
      const Eigen::Vector3d b(x[i], y[i], z[i]);
      // The batch loop may use FMA (x86-64-v3 clone): equal up to rounding amplified by eq 21's conditioning.
      const double tol = 1e-12 * std::max(1.0, 1.0 / p.conditioning);
      ASSERT_LE(relError(b, p.P_c1), tol) << toString(m) << " point " << i;
      ASSERT_EQ(st[i], std::uint8_t(p.status));
      ASSERT_EQ(x[i], x2[i]);
      ASSERT_EQ(z[i], z2[i]);
    }
  }
  EXPECT_THROW(reconstructBatch(rig, {nullptr, nullptr, nullptr, nullptr, 3}, {}), InputError);
  BatchOptions three;
  three.threads = 3;
  EXPECT_THROW(reconstructBatch(rig, {u1.data(), v1.data(), u2.data(), v2.data(), n}, {u1.data(), v1.data(), u2.data()}, three),
               InputError);
}

TEST(StereoBatch, StridedRowsMatchTheScalarSolution) {
  // (N, 4) rows in, (N, 3) rows out (the Python module's layout): the strided loop against the
  // scalar reconstruct(), with both thread counts and every method.
  std::mt19937_64 rng(38);
  const StereoRig rig = randomRig(rng);
  const std::vector<Sample> pts = visiblePoints(rig, rng, 6000);
  const std::size_t n = pts.size();
  std::vector<double> rows(4 * n), out(3 * n), out2(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    rows[4 * i] = pts[i].uv1.x(); rows[4 * i + 1] = pts[i].uv1.y(); rows[4 * i + 2] = pts[i].uv2.x(); rows[4 * i + 3] = pts[i].uv2.y();
  }
  for (StereoMethod m : {StereoMethod::Paper, StereoMethod::Lsq, StereoMethod::Optimal, StereoMethod::Auto}) {
    std::vector<std::uint8_t> st(n);
    BatchOptions opt;
    opt.stereo.method = m;
    const PixelPairsView in{rows.data(), rows.data() + 1, rows.data() + 2, rows.data() + 3, n, 4};
    reconstructBatch(rig, in, {out.data(), out.data() + 1, out.data() + 2, st.data(), nullptr, 3}, opt);
    opt.threads = 2;
    reconstructBatch(rig, in, {out2.data(), out2.data() + 1, out2.data() + 2, nullptr, nullptr, 3}, opt);
    for (std::size_t i = 0; i < n; ++i) {
      const StereoPoint p = reconstruct(rig, pts[i].uv1, pts[i].uv2, {m});
      const double tol = 1e-12 * std::max(1.0, 1.0 / p.conditioning);
      ASSERT_LE(relError(Eigen::Vector3d(out[3 * i], out[3 * i + 1], out[3 * i + 2]), p.P_c1), tol) << toString(m) << " point " << i;
      ASSERT_EQ(st[i], std::uint8_t(p.status));
      ASSERT_EQ(out[3 * i + 2], out2[3 * i + 2]);
    }
  }
  const PixelPairsView zero{rows.data(), rows.data() + 1, rows.data() + 2, rows.data() + 3, n, 0};
  EXPECT_THROW(reconstructBatch(rig, zero, {out.data(), out.data() + 1, out.data() + 2, nullptr, nullptr, 3}), InputError);
}

TEST(RigIo, RoundTripAndErrors) {
  std::mt19937_64 rng(37);
  const StereoRig rig = randomRig(rng);
  const std::string file = (std::filesystem::temp_directory_path() / "asv_rig_test.yaml").string();
  saveRig(file, {rig, Pose(), std::nullopt});
  const RigFile back = loadRig(file);
  EXPECT_LT(distance(back.rig.c2Mc1(), rig.c2Mc1()).rotation_rad, 1e-15);
  EXPECT_EQ(back.rig.camera2().fx(), rig.camera2().fx());
  EXPECT_EQ(back.rig.camera1().k(), rig.camera1().k());
  EXPECT_TRUE(back.eMc1.has_value());
  EXPECT_FALSE(back.eMc2.has_value());
  const std::string mm = (std::filesystem::temp_directory_path() / "asv_rig_mm.yaml").string();
  std::ofstream(mm) << "camera1: {fx_px: 800, mu: 1, u0_px: 0, v0_px: 0, width_px: 640, height_px: 480}\ncamera2: {fx_px: 800, mu: 1, u0_px: 0, v0_px: 0, width_px: 640, height_px: 480}\n"
                       "c2Mc1: {translation_m: [120, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}\n";
  EXPECT_THROW(loadRig(mm), InputError);
  std::ofstream(mm) << "camera1: ../nope.xml\ncamera2: {fx_px: 800, mu: 1, u0_px: 0, v0_px: 0}\n"
                       "c2Mc1: {translation_m: [0.1, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}\n";
  EXPECT_THROW(loadRig(mm), InputError);
}

TEST(StereoLens, BrownConradyRigsReconstructExactlyInEveryMethodAndTheBatchAgrees) {
  // Pixels projected through strong lens models (camera 1: k1 = -0.36 alone, which folds at
  // r = 0.962, i.e. 0.641 distorted; camera 2: rational): every method recovers the points, the
  // batch (chunked undistortion) gives the scalar API's answer, and a pixel past camera 1's largest
  // distorted radius is flagged outside_distortion, not solved.
  std::mt19937_64 rng(41);
  Eigen::VectorXd c(5);
  c << -0.36, 0.0, 1e-3, -5e-4, 0.0;
  const CameraModel c1(400.0, 1.0, 322.0, 241.0, LensDistortion(DistortionModel::BrownConrady, c), 640, 480);
  Eigen::VectorXd r(8);
  r << -0.30, 0.09, -4e-4, 2e-4, 0.01, 0.02, 0.004, 0.001;
  const CameraModel c2(420.0, 0.99, 318.0, 236.0, LensDistortion(DistortionModel::Rational, r), 640, 480);
  const StereoRig rig(c1, c2, Pose(Quaternion::fromAxisAngle(Eigen::Vector3d(0, 1, 0), 0.08), {-0.12, 0.003, 0.002}));
  std::uniform_real_distribution<double> xy(-0.6, 0.6), z(0.4, 3.0);
  std::vector<double> u1, v1, u2, v2;
  std::vector<Eigen::Vector3d> truth;
  while (truth.size() < 300) {
    const double Z = z(rng);
    const Eigen::Vector3d P(xy(rng) * Z, xy(rng) * Z * 0.7, Z);
    Eigen::Vector2d a, b;
    if (!c1.project(P, a) || !c2.project(rig.c2Mc1().act(P), b)) continue;
    truth.push_back(P);
    u1.push_back(a.x()); v1.push_back(a.y()); u2.push_back(b.x()); v2.push_back(b.y());
  }
  u1[7] = 322.0 + 400.0 * 0.75;  // distorted radius 0.75 > 0.641: no undistorted point maps there
  for (const StereoMethod m : {StereoMethod::Paper, StereoMethod::Lsq, StereoMethod::Optimal, StereoMethod::Auto}) {
    std::vector<double> x(truth.size()), y(truth.size()), zz(truth.size());
    std::vector<std::uint8_t> st(truth.size());
    BatchOptions opt;
    opt.stereo.method = m;
    reconstructBatch(rig, {u1.data(), v1.data(), u2.data(), v2.data(), truth.size(), 1}, {x.data(), y.data(), zz.data(), st.data(), nullptr, 1}, opt);
    for (std::size_t i = 0; i < truth.size(); ++i) {
      const StereoPoint p = reconstruct(rig, {u1[i], v1[i]}, {u2[i], v2[i]}, {m});
      ASSERT_EQ(st[i], std::uint8_t(p.status)) << toString(m) << " point " << i;
      if (i == 7) {
        EXPECT_EQ(p.status, PointStatus::OutsideDistortion);
        EXPECT_TRUE(std::isnan(zz[i]));
        continue;
      }
      if (p.status == PointStatus::NearSingular && m == StereoMethod::Paper) continue;
      EXPECT_LE(relError(p.P_c1, truth[i]), 1e-8) << toString(m) << " point " << i;
      // The batch undistorts by its own (branch-free) Newton steps, to the same 1e-7 px: the same truth.
      EXPECT_LE(relError(Eigen::Vector3d(x[i], y[i], zz[i]), truth[i]), 1e-8) << toString(m) << " batch point " << i;
    }
  }
}
