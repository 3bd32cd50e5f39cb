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
