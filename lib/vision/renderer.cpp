// SPDX-License-Identifier: GPL-2.0-or-later
#include "vision/renderer.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <visp3/core/vpImageConvert.h>
#include <visp3/robot/vpImageSimulator.h>

#include "geometry/error.h"
#include "geometry/visp_bridge.h"

namespace asv {

struct TagRenderer::Impl {
  vpImage<unsigned char> texture;
  vpColVector X[4];
};

TagRenderer::TagRenderer(const TargetSpec& spec, int id) : impl_(std::make_unique<Impl>()) {
  if (spec.kind != TargetSpec::Kind::AprilTag) throw InputError("TagRenderer: the target is not an AprilTag");
  apriltag_family_t* family = tag36h11_create();
  if (id < 0 || static_cast<std::uint32_t>(id) >= family->ncodes) {
    tag36h11_destroy(family);
    throw InputError("TagRenderer: tag id " + std::to_string(id) + " is not in the 36h11 family");
  }
  image_u8_t* bitmap = apriltag_to_image(family, id);
  const int cells = bitmap->width;                      // total width, white border included
  const int black_cells = family->width_at_border;      // the black square (ViSP's tag size)
  constexpr int kScale = 16;                            // texture pixels per cell (sharp edges)
  impl_->texture.resize(static_cast<unsigned>(cells * kScale), static_cast<unsigned>(cells * kScale));
  for (int r = 0; r < cells * kScale; ++r)
    for (int c = 0; c < cells * kScale; ++c) impl_->texture[r][c] = bitmap->buf[(r / kScale) * bitmap->stride + c / kScale];
  image_u8_destroy(bitmap);
  tag36h11_destroy(family);
  // vpImageSimulator puts the corner points X at the centres of the texture's corner pixels, so the
  // texture spans (cells * kScale - 1) pixel pitches; the black square's edges are black_cells *
  // kScale pitches apart, centred.
  const double h = 0.5 * spec.tag_size_m * (cells * kScale - 1.0) / (black_cells * kScale);
  // ViSP's tag frame (vpDetectorAprilTag::getTagsPoints3D): z out of the printed face, towards the
  // viewer, so the texture's rows run along -y: top-left, top-right, bottom-right, bottom-left.
  const double xs[4] = {-h, h, h, -h}, ys[4] = {h, h, -h, -h};
  for (int i = 0; i < 4; ++i) {
    impl_->X[i].resize(3);
    impl_->X[i][0] = xs[i];
    impl_->X[i][1] = ys[i];
    impl_->X[i][2] = 0.0;
  }
  const double s = 0.5 * spec.tag_size_m;
  corners_ = {{-s, s, 0}, {s, s, 0}, {s, -s, 0}, {-s, -s, 0}};
}

TagRenderer::~TagRenderer() = default;

vpImage<unsigned char> TagRenderer::render(const CameraModel& camera, const Pose& cMo, const RenderOptions& o) const {
  if (camera.width() <= 0 || camera.height() <= 0) throw InputError("TagRenderer: the camera needs an image size");
  if (o.supersample < 1 || o.supersample > 4) throw InputError("TagRenderer: supersample must be 1..4");
  const int s = o.supersample, W = camera.width(), H = camera.height();
  // Pinhole render at s x s; with distortion on a canvas large enough for the undistorted extent.
  const bool distorted = camera.k() != 0.0;
  double margin = 0.0;
  if (distorted) {
    for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0, 0), Eigen::Vector2d(W, 0), Eigen::Vector2d(0, H), Eigen::Vector2d(W, H)}) {
      const Eigen::Vector2d u = camera.undistortCentered(corner - Eigen::Vector2d(camera.u0(), camera.v0()));
      margin = std::max({margin, std::abs(u.x()) - std::max(camera.u0(), W - camera.u0()), std::abs(u.y()) - std::max(camera.v0(), H - camera.v0())});
    }
    margin = std::ceil(std::max(margin, 0.0)) + 2.0;
  }
  const int mw = static_cast<int>(margin);
  // Low-res coordinate x covers [x - 0.5, x + 0.5]; high-res index U has its centre at U / s - (s - 1) / (2 s).
  const double off = 0.5 * (s - 1);
  const vpCameraParameters cam_hi(camera.fx() * s, camera.fy() * s, (camera.u0() + mw) * s + off, (camera.v0() + mw) * s + off);
  vpImage<unsigned char> hi(static_cast<unsigned>((H + 2 * mw) * s), static_cast<unsigned>((W + 2 * mw) * s), o.background);
  vpImageSimulator sim;
  sim.setInterpolationType(vpImageSimulator::BILINEAR_INTERPOLATION);
  sim.init(impl_->texture, const_cast<vpColVector*>(impl_->X));
  sim.setCameraPosition(visp::toVisp(cMo));
  sim.getImage(hi, cam_hi);

  vpImage<unsigned char> hi_d;
  const vpImage<unsigned char>* src = &hi;
  if (distorted) {
    // Each high-res pixel of the distorted image samples the pinhole render at its undistorted place.
    hi_d.resize(static_cast<unsigned>(H * s), static_cast<unsigned>(W * s));
    for (int V = 0; V < H * s; ++V) {
      for (int U = 0; U < W * s; ++U) {
        const Eigen::Vector2d xi((U - off) / s - camera.u0(), (V - off) / s - camera.v0());
        const Eigen::Vector2d xu = camera.undistortCentered(xi);
        const double fu = (xu.x() + camera.u0() + mw) * s + off, fv = (xu.y() + camera.v0() + mw) * s + off;
        const int u0 = static_cast<int>(std::floor(fu)), v0 = static_cast<int>(std::floor(fv));
        if (u0 < 0 || v0 < 0 || u0 + 1 >= static_cast<int>(hi.getWidth()) || v0 + 1 >= static_cast<int>(hi.getHeight())) {
          hi_d[V][U] = o.background;
          continue;
        }
        const double a = fu - u0, b = fv - v0;
        const double val = (1 - a) * (1 - b) * hi[v0][u0] + a * (1 - b) * hi[v0][u0 + 1] + (1 - a) * b * hi[v0 + 1][u0] + a * b * hi[v0 + 1][u0 + 1];
        hi_d[V][U] = static_cast<unsigned char>(std::lround(val));
      }
    }
    src = &hi_d;
  }
  // Area average of s x s blocks and exposure; then blur and noise only when asked for.
  vpImage<unsigned char> I(static_cast<unsigned>(H), static_cast<unsigned>(W));
  const bool post = o.blur_sigma_px > 0 || o.noise_sigma > 0;
  cv::Mat out;
  if (post) out.create(H, W, CV_32F);
  const double scale = o.exposure / (s * s);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      int acc = 0;
      for (int dv = 0; dv < s; ++dv) {
        const unsigned char* row = (*src)[v * s + dv] + u * s;  // no margin: mw = 0 without distortion
        for (int du = 0; du < s; ++du) acc += row[du];
      }
      const double g = acc * scale;
      if (post) out.at<float>(v, u) = static_cast<float>(g);
      else I[v][u] = static_cast<unsigned char>(std::lround(std::min(g, 255.0)));
    }
  }
  if (post) {
    if (o.blur_sigma_px > 0) cv::GaussianBlur(out, out, cv::Size(0, 0), o.blur_sigma_px);
    std::mt19937_64 rng(o.seed);
    std::normal_distribution<float> noise(0.0f, static_cast<float>(o.noise_sigma > 0 ? o.noise_sigma : 1.0));
    for (int v = 0; v < H; ++v) {
      for (int u = 0; u < W; ++u) {
        const float g = out.at<float>(v, u) + (o.noise_sigma > 0 ? noise(rng) : 0.0f);
        I[v][u] = static_cast<unsigned char>(std::lround(std::clamp(g, 0.0f, 255.0f)));
      }
    }
  }
  return I;
}

}  // namespace asv
