// SPDX-License-Identifier: GPL-2.0-or-later
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/core/vpPixelMeterConversion.h>

#include "camera/camera_io.h"
#include "geometry/error.h"
#include "support/test_util.h"

using namespace asv;

namespace {
CameraModel paperCamera1() { return readCameraYaml(test::sourcePath("config/cameras/paper_c1.yaml")); }
CameraModel paperCamera2() { return readCameraYaml(test::sourcePath("config/cameras/paper_c2.yaml")); }
std::string tempPath(const std::string& name) { return (std::filesystem::temp_directory_path() / name).string(); }
}  // namespace

TEST(CameraModel, ProjectInvertsUndistortOverTheWholeImage) {
  for (const CameraModel& cam : {paperCamera1(), paperCamera2(), CameraModel(600, 1.0, 320, 240, 5e-7, 640, 480)}) {
    double worst = 0.0;
    for (int v = 0; v <= cam.height(); v += 4) {
      for (int u = 0; u <= cam.width(); u += 4) {
        const Eigen::Vector2d uv(u, v);
        ASSERT_TRUE(cam.inDistortionDomain(uv));
        const Eigen::Vector2d n = cam.undistortToNormalized(uv);
        for (double depth : {0.3, 2.0}) {
          const Eigen::Vector2d back = cam.project(Eigen::Vector3d(n.x() * depth, n.y() * depth, depth));
          worst = std::max(worst, (back - uv).norm());
        }
      }
    }
    EXPECT_LT(worst, 1e-9) << "fx " << cam.fx() << " k " << cam.k();
  }
}

TEST(CameraModel, ForwardModelSatisfiesEq4And5) {
  // The closed-form forward model must satisfy eq 4-5 exactly: x_i / (1 - k rho_i^2) = fx x_c / z_c.
  const CameraModel cam = paperCamera1();
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d P(u(rng), u(rng), 1.0);
    const Eigen::Vector2d uv = cam.project(P);
    const double xi = uv.x() - cam.u0(), yi = uv.y() - cam.v0();
    const double rho2 = cam.mu() * cam.mu() * xi * xi + yi * yi;
    EXPECT_NEAR(xi / (1 - cam.k() * rho2), cam.fx() * P.x() / P.z(), 1e-9);
    EXPECT_NEAR(yi / (1 - cam.k() * rho2), cam.fy() * P.y() / P.z(), 1e-9);
  }
}

TEST(CameraModel, WithoutDistortionAgreesWithVispConversions) {
  const CameraModel cam(812.5, 1.013, 331.2, 244.9, 0.0, 640, 480);
  const vpCameraParameters vc = cam.toVisp();
  EXPECT_EQ(vc.get_projModel(), vpCameraParameters::perspectiveProjWithoutDistortion);
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  for (int i = 0; i < 1000; ++i) {
    const double x = u(rng), y = u(rng);
    double uu = 0, vv = 0;
    vpMeterPixelConversion::convertPoint(vc, x, y, uu, vv);
    const Eigen::Vector2d ours = cam.project(Eigen::Vector3d(x, y, 1.0));
    EXPECT_NEAR(ours.x(), uu, 1e-12);
    EXPECT_NEAR(ours.y(), vv, 1e-12);
    double xb = 0, yb = 0;
    vpPixelMeterConversion::convertPoint(vc, uu, vv, xb, yb);
    const Eigen::Vector2d n = cam.undistortToNormalized({uu, vv});
    EXPECT_NEAR(n.x(), xb, 1e-15);
    EXPECT_NEAR(n.y(), yb, 1e-15);
  }
}

TEST(CameraModel, VispDistortionIsTheFirstOrderOfThePaperModel) {
  const CameraModel cam = paperCamera1();
  const vpCameraParameters vc = cam.toVisp();
  ASSERT_EQ(vc.get_projModel(), vpCameraParameters::perspectiveProjWithDistortion);
  EXPECT_DOUBLE_EQ(vc.get_kdu(), cam.k() * cam.fy() * cam.fy());
  EXPECT_DOUBLE_EQ(vc.get_kud(), -cam.k() * cam.fy() * cam.fy());
  // Undistortion (pixel -> metre) differs only by the higher orders of 1/(1 - k rho^2):
  // |x_paper - x_visp| <= (k rho^2)^2 / (1 - k rho^2) * |x| (relative), checked over the image.
  for (int v = 0; v <= cam.height(); v += 32) {
    for (int u = 0; u <= cam.width(); u += 32) {
      double xv = 0, yv = 0;
      vpPixelMeterConversion::convertPoint(vc, u, v, xv, yv);
      const Eigen::Vector2d n = cam.undistortToNormalized({double(u), double(v)});
      const double xi = u - cam.u0(), yi = v - cam.v0();
      const double krho2 = cam.k() * (cam.mu() * cam.mu() * xi * xi + yi * yi);
      const double bound = krho2 * krho2 / (1 - krho2) * n.norm() + 1e-15;
      EXPECT_LE((n - Eigen::Vector2d(xv, yv)).norm(), bound * 1.0000001) << u << "," << v;
    }
  }
  const CameraModel back = CameraModel::fromVisp(vc, cam.width(), cam.height());
  EXPECT_NEAR(back.k(), cam.k(), 1e-20);
  EXPECT_DOUBLE_EQ(back.fx(), cam.fx());
  EXPECT_NEAR(back.mu(), cam.mu(), 1e-15);
}

TEST(CameraModel, RejectsBadParametersAndUnprojectablePoints) {
  EXPECT_THROW(CameraModel(-800, 1, 0, 0), InputError);
  EXPECT_THROW(CameraModel(800, 0, 0, 0), InputError);
  EXPECT_THROW(CameraModel(800, 1, NAN, 0), InputError);
  const CameraModel cam = paperCamera2();
  Eigen::Vector2d uv(-1, -1);
  EXPECT_FALSE(cam.project(Eigen::Vector3d(0.1, 0.1, -1.0), uv));
  EXPECT_EQ(uv, Eigen::Vector2d(-1, -1));
  EXPECT_THROW(cam.project(Eigen::Vector3d(0.1, 0.1, 0.0)), DegenerateError);
  // k < 0: beyond rho_u^2 = -1/(4k) the forward model has no solution.
  EXPECT_FALSE(cam.project(Eigen::Vector3d(100.0, 0.0, 1.0), uv));
}

TEST(CameraIo, VispXmlRoundTripAndRealDataset) {
  const std::string xml = tempPath("asv_camera_test.xml");
  std::filesystem::remove(xml);
  const CameraModel cam(601.0670294, 602.4186662 / 601.0670294, 321.3921431, 236.8025954, 0.0, 640, 480);
  writeVispCameraXml(xml, cam);
  const VispCamera back = readVispCameraXml(xml);
  EXPECT_NEAR(back.parameters.get_px(), cam.fx(), 1e-6);
  EXPECT_NEAR(back.parameters.get_py(), cam.fy(), 1e-6);
  EXPECT_EQ(back.width, 640u);
  // ViSP's own file from the eye-to-hand recording, with kud/kdu.
  const VispCamera real = readVispCameraXml(test::datasetPath("visp-3.7-franka-eye-to-hand/franka_camera_visp.xml"));
  EXPECT_EQ(real.parameters.get_projModel(), vpCameraParameters::perspectiveProjWithDistortion);
  EXPECT_NEAR(real.parameters.get_px(), 601.0670294, 1e-7);
  EXPECT_NEAR(real.parameters.get_kud(), 0.05663697965, 1e-11);
  EXPECT_NEAR(real.parameters.get_kdu(), -0.05584121348, 1e-11);
  EXPECT_EQ(real.height, 480u);
  // Numbers ViSP's parser would read as atof does (0, a prefix, inf, nan) are refused, named.
  std::ifstream original(test::datasetPath("visp-3.7-franka-eye-to-hand/franka_camera_visp.xml"));
  const std::string text((std::istreambuf_iterator<char>(original)), std::istreambuf_iterator<char>());
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{{"<u0>321.3921431</u0>", "<u0>abc</u0>"},
                                                                                {"<u0>321.3921431</u0>", "<u0>321.39xyz</u0>"},
                                                                                {"<px>601.0670294</px>", "<px>inf</px>"},
                                                                                {"<kdu>-0.05584121348</kdu>", "<kdu>.nan</kdu>"},
                                                                                {"<image_width>640</image_width>", "<image_width>0x7fffffffffffffff</image_width>"}}) {
    std::string bad = text;
    ASSERT_NE(bad.find(from), std::string::npos) << from;
    bad.replace(bad.find(from), from.size(), to);
    const std::string file = tempPath("asv_camera_bad.xml");
    std::ofstream(file) << bad;
    try {
      readVispCameraXml(file);
      ADD_FAILURE() << "accepted " << to;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(to), std::string::npos) << e.what();
    }
  }
}

TEST(CameraIo, YamlRoundTripAndErrors) {
  const std::string yaml = tempPath("asv_camera_test.yaml");
  const CameraModel cam = paperCamera1();
  writeCameraYaml(yaml, cam);
  const CameraModel back = readCameraYaml(yaml);
  EXPECT_EQ(back.fx(), cam.fx());
  EXPECT_EQ(back.mu(), cam.mu());
  EXPECT_EQ(back.k(), cam.k());
  EXPECT_EQ(back.width(), cam.width());
  EXPECT_THROW(readCamera("/nonexistent/cam.xml"), InputError);
  EXPECT_THROW(readCamera("/nonexistent/cam.txt"), InputError);
  const std::string bad = tempPath("asv_camera_bad.yaml");
  std::ofstream(bad) << "fx_px: .nan\nmu: 1\nu0_px: 0\nv0_px: 0\n";
  try {
    readCameraYaml(bad);
    FAIL() << "NaN focal length accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fx_px"), std::string::npos) << e.what();
  }
  const std::string garbage = tempPath("asv_camera_garbage.xml");
  std::ofstream(garbage) << "<root><camera><px>abc";
  EXPECT_THROW(readVispCameraXml(garbage), InputError);
}

// --- Lens models (Brown-Conrady, rational), their files -------------------------------------------

#include <opencv2/calib3d.hpp>

#include "camera/camera_formats.h"
#include "stereo/rig_io.h"

namespace {
/// A Point Grey Bumblebee2-like wide lens (k1 = -0.36, k2 = +0.18) with tangential terms.
CameraModel wideLens(DistortionModel model = DistortionModel::BrownConrady) {
  Eigen::VectorXd c(model == DistortionModel::Rational ? 8 : 5);
  c.head<5>() << -0.36, 0.18, 1.2e-3, -8e-4, -0.02;
  if (model == DistortionModel::Rational) c.tail<3>() << 0.05, 0.01, 0.002;
  return CameraModel(400.0, 1.01, 322.5, 241.0, LensDistortion(model, c), 640, 480);
}

std::string tempFile(const std::string& name, const std::string& text = "") {
  const std::string f = (std::filesystem::temp_directory_path() / name).string();
  if (!text.empty()) std::ofstream(f) << text;
  return f;
}
}  // namespace

TEST(Lens, ProjectionMatchesOpenCvsProjectPoints) {
  // An independent formulation of the forward model: cv::projectPoints with the same K and D.
  for (const DistortionModel model : {DistortionModel::BrownConrady, DistortionModel::Rational}) {
    const CameraModel cam = wideLens(model);
    const cv::Matx33d K(cam.fx(), 0, cam.u0(), 0, cam.fy(), cam.v0(), 0, 0, 1);
    const Eigen::VectorXd d = cam.lens().coefficients();
    std::vector<double> D(d.data(), d.data() + d.size());
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> xy(-0.7, 0.7), z(0.3, 3.0);
    std::vector<cv::Point3d> P;
    for (int i = 0; i < 200; ++i) {
      const double Z = z(rng);
      P.emplace_back(xy(rng) * Z, xy(rng) * Z * 0.75, Z);
    }
    std::vector<cv::Point2d> uv;
    cv::projectPoints(P, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, uv);
    for (std::size_t i = 0; i < P.size(); ++i) {
      const Eigen::Vector2d ours = cam.project(Eigen::Vector3d(P[i].x, P[i].y, P[i].z));
      EXPECT_LT((ours - Eigen::Vector2d(uv[i].x, uv[i].y)).norm(), 1e-9) << toString(model) << " point " << i;
    }
  }
}

TEST(Lens, UndistortionInvertsTheModelTo1e6PxOverTheImage) {
  for (const DistortionModel model : {DistortionModel::BrownConrady, DistortionModel::Rational}) {
    const CameraModel cam = wideLens(model);
    double worst = 0;
    for (int v = 0; v < 480; v += 8) {
      for (int u = 0; u < 640; u += 8) {
        Eigen::Vector2d xn;
        ASSERT_TRUE(cam.tryUndistortToNormalized({u, v}, xn)) << "(" << u << ", " << v << ")";
        worst = std::max(worst, (cam.project(Eigen::Vector3d(xn.x(), xn.y(), 1.0)) - Eigen::Vector2d(u, v)).norm());
      }
    }
    EXPECT_LT(worst, 1e-6) << toString(model);
  }
}

TEST(Lens, TheBatchInverseIsTheCarefulOneInAndBeyondTheImage) {
  // The batch path (a start fitted to the image, a float and a double Newton step, the residual's
  // check) against the careful backtracking inverse, point by point: inside the image, up to twice
  // as far out (past the fitted range, where the careful inverse takes over), past a fold, NaN.
  Eigen::VectorXd fold = Eigen::VectorXd::Zero(5);
  fold[0] = -0.36;
  const std::vector<CameraModel> cams = {wideLens(), wideLens(DistortionModel::Rational),
                                         CameraModel(400.0, 1.0, 320.0, 240.0, LensDistortion(DistortionModel::BrownConrady, fold), 640, 480)};
  std::vector<double> u, v;
  for (int j = -240; j <= 720; j += 12) {
    for (int i = -320; i <= 960; i += 12) {
      u.push_back(i + 0.37);
      v.push_back(j + 0.61);
    }
  }
  u.push_back(NAN);
  v.push_back(100.0);
  const std::size_t n = u.size();
  for (const CameraModel& cam : cams) {
    std::vector<double> uu(n), vu(n), xs(n), ys(n), strided(2 * n);
    std::vector<std::uint8_t> ok(n), ok_n(n), ok_s(n);
    cam.undistortPixelsMany(u.data(), v.data(), 1, n, uu.data(), vu.data(), ok.data());
    cam.undistortToNormalizedMany(u.data(), v.data(), 1, n, xs.data(), ys.data(), ok_n.data());
    for (std::size_t i = 0; i < n; ++i) strided[2 * i] = u[i], strided[2 * i + 1] = v[i];
    std::vector<double> us(n), vs(n);
    cam.undistortPixelsMany(strided.data(), strided.data() + 1, 2, n, us.data(), vs.data(), ok_s.data());
    int inside = 0, failed = 0;
    for (std::size_t i = 0; i < n; ++i) {
      Eigen::Vector2d careful;
      const bool c_ok = std::isfinite(u[i]) &&
                        cam.lens().undistort({(u[i] - cam.u0()) / cam.fx(), (v[i] - cam.v0()) / cam.fy()}, careful, 1e-7 / cam.fx());
      ASSERT_EQ(ok[i] != 0, c_ok) << toString(cam.distortionModel()) << " (" << u[i] << ", " << v[i] << ")";
      ASSERT_EQ(ok_n[i], ok[i]);
      ASSERT_EQ(ok_s[i], ok[i]);
      if (!c_ok) {
        EXPECT_TRUE(std::isnan(uu[i]) && std::isnan(xs[i]));
        ++failed;
        continue;
      }
      EXPECT_LT(std::hypot(uu[i] - (cam.u0() + cam.fx() * careful.x()), vu[i] - (cam.v0() + cam.fy() * careful.y())), 1e-6);
      EXPECT_LT(std::hypot(xs[i] - careful.x(), ys[i] - careful.y()) * cam.fx(), 1e-6);
      EXPECT_EQ(us[i], uu[i]);
      EXPECT_EQ(vs[i], vu[i]);
      inside += u[i] >= 0 && u[i] < 640 && v[i] >= 0 && v[i] < 480;
    }
    EXPECT_GT(inside, 1000);  // of the 2,120 grid points in the image (the folding lens images fewer)
    EXPECT_GE(failed, 1);  // at least the NaN; the folding lens fails on every pixel past r_d = 256.6 px
  }
  LensDistortion lens = cams[0].lens();
  EXPECT_THROW(lens.fitInverseWithin(NAN), InputError);
  EXPECT_THROW(lens.fitInverseWithin(0.0), InputError);
}

TEST(Lens, PastTheFoldTheInverseFailsWithAStatus) {
  // k1 = -0.36 alone: r (1 + k1 r^2) stops increasing at r = 1 / sqrt(3 * 0.36) = 0.9623; its
  // image, r_d = 0.6415 (px: 400 * 0.6415 = 256.6 from the centre), is the largest distorted radius.
  Eigen::VectorXd c = Eigen::VectorXd::Zero(5);
  c[0] = -0.36;
  const CameraModel cam(400.0, 1.0, 320.0, 240.0, LensDistortion(DistortionModel::BrownConrady, c), 640, 480);
  EXPECT_NEAR(cam.lens().foldRadius(), 1.0 / std::sqrt(1.08), 1e-9);
  Eigen::Vector2d xn;
  EXPECT_TRUE(cam.tryUndistortToNormalized({320.0 + 250.0, 240.0}, xn));
  EXPECT_LT(xn.norm(), cam.lens().foldRadius());
  EXPECT_FALSE(cam.tryUndistortToNormalized({320.0 + 260.0, 240.0}, xn));  // no undistorted point maps there
  EXPECT_FALSE(cam.inDistortionDomain({320.0 + 300.0, 240.0 + 100.0}));
  EXPECT_THROW(cam.undistortToNormalized({320.0 + 300.0, 240.0}), DegenerateError);
  Eigen::Vector2d uv;
  EXPECT_FALSE(cam.project(Eigen::Vector3d(1.0, 0.0, 1.0), uv));  // r = 1 > the fold
  EXPECT_THROW(cam.toVisp(), InputError);  // ViSP 3.5 holds no Brown-Conrady model
}

TEST(Lens, FilesRoundTripInEveryFormat) {
  const CameraModel cam = wideLens();
  const CameraModel rational = wideLens(DistortionModel::Rational);
  const auto same = [](const CameraModel& a, const CameraModel& b) {
    EXPECT_NEAR(a.fx(), b.fx(), 1e-9);
    EXPECT_NEAR(a.fy(), b.fy(), 1e-9);
    EXPECT_NEAR(a.u0(), b.u0(), 1e-9);
    EXPECT_EQ(a.distortionModel(), b.distortionModel());
    EXPECT_LT((a.lens().coefficients() - b.lens().coefficients()).norm(), 1e-12);
    EXPECT_EQ(a.width(), b.width());
    EXPECT_EQ(a.height(), b.height());
  };
  const std::string yaml = tempFile("asv_lens.yaml");
  writeCameraYaml(yaml, rational);
  same(readCamera(yaml), rational);
  for (const std::string ext : {".yml", ".xml"}) {
    const std::string f = tempFile("asv_lens_opencv" + ext);
    writeOpenCvCamera(f, cam);
    EXPECT_EQ(cameraFileFormat(f), CameraFileFormat::OpenCv);
    same(readCamera(f), cam);
  }
  // Kalibr's radtan holds k1 k2 p1 p2 only.
  Eigen::VectorXd c4 = cam.lens().coefficients();
  c4[4] = 0.0;
  const CameraModel radtan(cam.fx(), cam.mu(), cam.u0(), cam.v0(), LensDistortion(DistortionModel::BrownConrady, c4), 640, 480);
  const Pose c2Mc1(Quaternion::fromAxisAngle(Eigen::Vector3d(0.2, 1, 0).normalized(), 0.05), {-0.12, 0.002, 0.001});
  const std::string chain = tempFile("asv_camchain.yaml");
  EXPECT_THROW(writeKalibrCamchain(chain, cam, cam, c2Mc1), InputError);  // k3 != 0
  writeKalibrCamchain(chain, radtan, radtan, c2Mc1);
  const RigFile rig = loadRig(chain);
  same(rig.rig.camera1(), radtan);
  EXPECT_LT(distance(rig.rig.c2Mc1(), c2Mc1).rotation_rad, 1e-12);
  EXPECT_LT((rig.rig.c2Mc1().t - c2Mc1.t).norm(), 1e-15);
  // The rig file keeps the lens models.
  const std::string rig_file = tempFile("asv_lens_rig.yaml");
  saveRig(rig_file, {StereoRig(cam, rational, c2Mc1), std::nullopt, std::nullopt});
  same(loadRig(rig_file).rig.camera2(), rational);
}

TEST(Lens, ReadsOpenCvsOwnCalibrationSampleFile) {
  // left_intrinsics.yml as OpenCV's calibration sample wrote it (Debian's opencv-doc).
  const CameraModel c = readCamera(std::string(ASV_OPENCV_SAMPLES_DIR) + "/left_intrinsics.yml");
  EXPECT_DOUBLE_EQ(c.fx(), 5.3591573396163199e+02);
  EXPECT_DOUBLE_EQ(c.u0(), 3.4228315473308373e+02);
  EXPECT_EQ(c.width(), 640);
  EXPECT_EQ(c.height(), 480);
  EXPECT_EQ(c.distortionModel(), DistortionModel::BrownConrady);
  EXPECT_DOUBLE_EQ(c.lens().coefficients()[4], 2.3839153080878486e-01);
}

TEST(Lens, BadCameraAndRigFilesAreRefusedByName) {
  const auto refused = [](const std::string& file, const std::string& expect) {
    try {
      (void)loadRig(file);
      ADD_FAILURE() << file << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  };
  const std::string cam = "{fx_px: 500, mu: 1, u0_px: 320, v0_px: 240, width_px: 640, height_px: 480";
  const std::string t = "c2Mc1: {translation_m: [0.1, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}\n";
  refused(tempFile("asv_bad_model.yaml", "camera1: " + cam + ", distortion: {model: fisheye, coefficients: [0.1]}}\ncamera2: " + cam + "}\n" + t),
          "unknown distortion model 'fisheye'");
  refused(tempFile("asv_bad_nan.yaml", "camera1: " + cam + ", distortion: {model: brown_conrady, coefficients: [0.1, .nan, 0, 0, 0]}}\ncamera2: " + cam + "}\n" + t),
          "camera1.distortion.coefficients");
  refused(tempFile("asv_bad_count.yaml", "camera1: " + cam + ", distortion: {model: rational, coefficients: [0.1, 0, 0]}}\ncamera2: " + cam + "}\n" + t),
          "rational takes 8 coefficients");
  refused(tempFile("asv_bad_rot.yaml", "camera1: " + cam + "}\ncamera2: " + cam + "}\nc2Mc1: {translation_m: [0.1, 0, 0], rotation_matrix: [[1, 0, 0], [0, 1, 0.1], [0, 0, 1]]}\n"),
          "orthonormal");
  refused(tempFile("asv_bad_size.yaml", "camera1: {fx_px: 500, mu: 1, u0_px: 320, v0_px: 240}\ncamera2: " + cam + "}\n" + t), "image size");
  const std::string cv12 = tempFile("asv_bad_cv12.yml", "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                                    "   data: [500., 0., 320., 0., 500., 240., 0., 0., 1.]\ndistortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 12\n   dt: d\n"
                                    "   data: [0.1, 0., 0., 0., 0., 0., 0., 0., 0.01, 0., 0., 0.]\n");
  EXPECT_THROW(readCamera(cv12), InputError);
  // OpenCV 4.6's YAML parser never returns on this input (found by fuzz_camera); asv's reader
  // refuses it with the line yaml-cpp stopped at.
  const std::string hang = tempFile("asv_cv_hang.yml", "%YAML 1.0\n -p\np\n-");
  try {
    (void)readCamera(hang);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(hang), std::string::npos) << e.what();
  }
  const std::string short_data = tempFile("asv_cv_short.yml", "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                                          "   data: [500., 0., 320., 0., 500., 240., 0., 0.]\n");
  try {
    (void)readCamera(short_data);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("camera_matrix.data"), std::string::npos) << e.what();
  }
}
