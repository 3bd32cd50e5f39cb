// SPDX-License-Identifier: GPL-2.0-or-later
#include "vision/renderer.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <visp3/core/vpImageConvert.h>
#include <visp3/robot/vpImageSimulator.h>

#include "geometry/error.h"
#include "geometry/visp_bridge.h"

namespace asv {

struct TagRenderer::Impl {
  vpImage<unsigned char> texture;
  vpColVector X[4];
};

namespace {
// The texture's corner points for vpImageSimulator: it puts them at the centres of the texture's
// corner pixels (top-left, top-right, bottom-right, bottom-left; rows run along -y).
void setCorners(vpColVector (&X)[4], double x_left, double x_right, double y_top, double y_bottom) {
  const double xs[4] = {x_left, x_right, x_right, x_left}, ys[4] = {y_top, y_top, y_bottom, y_bottom};
  for (int i = 0; i < 4; ++i) {
    X[i].resize(3);
    X[i][0] = xs[i];
    X[i][1] = ys[i];
    X[i][2] = 0.0;
  }
}
}  // namespace

TagRenderer::TagRenderer(const TargetSpec& spec, int id) : impl_(std::make_unique<Impl>()) {
  if (spec.kind != TargetSpec::Kind::AprilTag && spec.kind != TargetSpec::Kind::AprilGrid) {
    throw InputError("TagRenderer: the target is not an AprilTag or an AprilGrid");
  }
  apriltag_family_t* family = tag36h11_create();
  const int first = spec.kind == TargetSpec::Kind::AprilGrid ? 0 : id;
  const int count = spec.kind == TargetSpec::Kind::AprilGrid ? spec.rows * spec.cols : 1;
  if (first < 0 || static_cast<std::uint32_t>(first + count) > family->ncodes) {
    tag36h11_destroy(family);
    throw InputError("TagRenderer: tag id " + std::to_string(first + count - 1) + " is not in the 36h11 family");
  }
  const int black_cells = family->width_at_border;  // the black square (ViSP's tag size), 8 for 36h11
  if (spec.kind == TargetSpec::Kind::AprilTag) {
    image_u8_t* bitmap = apriltag_to_image(family, id);
    const int cells = bitmap->width;  // total width, white border included
    constexpr int kScale = 16;        // texture pixels per cell (sharp edges)
    impl_->texture.resize(static_cast<unsigned>(cells * kScale), static_cast<unsigned>(cells * kScale));
    for (int r = 0; r < cells * kScale; ++r)
      for (int c = 0; c < cells * kScale; ++c) impl_->texture[r][c] = bitmap->buf[(r / kScale) * bitmap->stride + c / kScale];
    image_u8_destroy(bitmap);
    // The texture spans (cells * kScale - 1) pixel pitches between its corner pixel centres; the
    // black square's edges are black_cells * kScale pitches apart, centred on the tag frame (ViSP's
    // getTagsPoints3D: z out of the printed face).
    const double h = 0.5 * spec.tag_size_m * (cells * kScale - 1.0) / (black_cells * kScale);
    setCorners(impl_->X, -h, h, h, -h);
    const double s = 0.5 * spec.tag_size_m;
    corners_ = {{-s, s, 0}, {s, s, 0}, {s, -s, 0}, {-s, -s, 0}};
  } else {
    // AprilGrid: the gap must be a whole number of texture pixels; find a resolution where it is.
    int ppc = 0;  // texture pixels per bit cell
    for (int k = 8; k <= 64 && !ppc; ++k) {
      const double gap = spec.tag_spacing * black_cells * k;
      if (std::abs(gap - std::round(gap)) < 1e-6) ppc = k;
    }
    if (!ppc) {
      tag36h11_destroy(family);
      throw InputError("TagRenderer: AprilGrid spacing " + std::to_string(spec.tag_spacing) +
                       " cannot be drawn exactly (use a multiple of 1/512 of the tag size, e.g. Kalibr's 0.3)");
    }
    const int gap_px = static_cast<int>(std::lround(spec.tag_spacing * black_cells * ppc)), tag_px = black_cells * ppc;
    const int W = 2 * ppc + spec.cols * tag_px + (spec.cols - 1) * gap_px, H = 2 * ppc + spec.rows * tag_px + (spec.rows - 1) * gap_px;
    impl_->texture.resize(static_cast<unsigned>(H), static_cast<unsigned>(W), 255);
    for (int t = 0; t < count; ++t) {
      image_u8_t* bitmap = apriltag_to_image(family, t);
      const int border = (bitmap->width - black_cells) / 2;  // the white cells around the black square
      const int col = t % spec.cols, row = t / spec.cols;    // row 0 at the bottom (y = 0)
      const int x0 = ppc + col * (tag_px + gap_px), y0 = ppc + (spec.rows - 1 - row) * (tag_px + gap_px);
      for (int r = 0; r < tag_px; ++r)
        for (int c = 0; c < tag_px; ++c)
          impl_->texture[y0 + r][x0 + c] = bitmap->buf[(border + r / ppc) * bitmap->stride + border + c / ppc];
      image_u8_destroy(bitmap);
    }
    const double p = spec.tag_size_m / tag_px;  // metres per texture pixel
    const double left = -ppc * p, top = (spec.rows * tag_px + (spec.rows - 1) * gap_px + ppc) * p;
    setCorners(impl_->X, left + 0.5 * p, left + (W - 0.5) * p, top - 0.5 * p, top - (H - 0.5) * p);
    for (int t = 0; t < count; ++t) {
      for (const Eigen::Vector3d& c : aprilGridTagCorners(spec, t)) corners_.push_back(c);
    }
  }
  tag36h11_destroy(family);
}

TagRenderer::~TagRenderer() = default;

vpImage<unsigned char> TagRenderer::render(const CameraModel& camera, const Pose& cMo, const RenderOptions& o) const {
  if (camera.width() <= 0 || camera.height() <= 0) throw InputError("TagRenderer: the camera needs an image size");
  if (o.supersample < 1 || o.supersample > 4) throw InputError("TagRenderer: supersample must be 1..4");
  const int s = o.supersample, W = camera.width(), H = camera.height();
  const bool distorted = camera.k() != 0.0;
  // Only the part of the image the tag covers is rendered: the box of its projection in undistorted
  // (pinhole) coordinates is the vpImageSimulator canvas, the box in distorted pixels the region
  // remapped from it; the rest of the image is background. Coordinates below are low-res pixels
  // from the principal point. The undistorted extent of the whole image bounds the canvas (the
  // whole extent when the tag crosses the camera plane and its projection is unbounded).
  Eigen::AlignedBox2d extent;
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(0, 0), Eigen::Vector2d(W, 0), Eigen::Vector2d(0, H), Eigen::Vector2d(W, H),
                                   Eigen::Vector2d(0.5 * W, 0), Eigen::Vector2d(0.5 * W, H), Eigen::Vector2d(0, 0.5 * H), Eigen::Vector2d(W, 0.5 * H)}) {
    const Eigen::Vector2d xi(p.x() - 0.5 - camera.u0(), p.y() - 0.5 - camera.v0());
    extent.extend(distorted ? camera.undistortCentered(xi) : xi);
  }
  // Nothing to draw when the printed face is turned away from the camera or the whole tag is behind
  // it (vpImageSimulator 3.5 also crashes on some of those poses).
  bool in_front = false;
  for (int i = 0; i < 4; ++i) in_front = in_front || cMo.act(Eigen::Vector3d(impl_->X[i][0], impl_->X[i][1], 0)).z() > 0;
  const bool facing = cMo.q.rotate(Eigen::Vector3d::UnitZ()).dot(-cMo.t) > 0;
  Eigen::AlignedBox2d box_u, box_d;  // the tag's projection, undistorted and distorted
  bool bounded = true;
  constexpr int kEdgeSamples = 16;   // a straight edge bends under distortion: sample it
  for (int e = 0; e < 4 && bounded; ++e) {
    const Eigen::Vector3d A(impl_->X[e][0], impl_->X[e][1], 0), B(impl_->X[(e + 1) % 4][0], impl_->X[(e + 1) % 4][1], 0);
    for (int i = 0; i < kEdgeSamples; ++i) {
      const Eigen::Vector3d P = cMo.act(A + (B - A) * (double(i) / kEdgeSamples));
      if (!(P.z() > 1e-9)) {
        bounded = false;
        break;
      }
      const Eigen::Vector2d xu(camera.fx() * P.x() / P.z(), camera.fy() * P.y() / P.z());
      box_u.extend(xu);
      Eigen::Vector2d uv;
      if (!camera.project(P, uv)) {
        bounded = false;
        break;
      }
      box_d.extend(Eigen::Vector2d(uv.x() - camera.u0(), uv.y() - camera.v0()));
    }
  }
  if (!bounded) {
    box_u = extent;
    box_d = Eigen::AlignedBox2d(Eigen::Vector2d(-camera.u0() - 0.5, -camera.v0() - 0.5), Eigen::Vector2d(W - 0.5 - camera.u0(), H - 0.5 - camera.v0()));
  }
  box_u = box_u.intersection(extent);
  // Output region in whole low-res pixels [x0, x1) x [y0, y1), 2 px of margin for the bilinear footprint.
  const int x0 = std::max(0, static_cast<int>(std::floor(box_d.min().x() + camera.u0())) - 2);
  const int y0 = std::max(0, static_cast<int>(std::floor(box_d.min().y() + camera.v0())) - 2);
  const int x1 = std::min(W, static_cast<int>(std::ceil(box_d.max().x() + camera.u0())) + 3);
  const int y1 = std::min(H, static_cast<int>(std::ceil(box_d.max().y() + camera.v0())) + 3);
  const bool visible = in_front && facing && !box_u.isEmpty() && x1 > x0 && y1 > y0;

  // Low-res coordinate x covers [x - 0.5, x + 0.5]; high-res index U has its centre at U / s - (s - 1) / (2 s).
  const double off = 0.5 * (s - 1);
  const int rw = visible ? x1 - x0 : 0, rh = visible ? y1 - y0 : 0;
  vpImage<unsigned char> hi_d(static_cast<unsigned>(rh * s), static_cast<unsigned>(rw * s));
  if (visible && !o.reference_simulator) {
    // Direct: each high-res output pixel's ray (undistorted exactly) meets the target plane through
    // the inverse of the plane's homography H = [r1 r2 t]; the texture is sampled bilinearly there.
    const Eigen::Matrix3d R = cMo.rotation();
    Eigen::Matrix3d Hm;
    Hm << R.col(0), R.col(1), cMo.t;
    const Eigen::Matrix3d Hinv = Hm.inverse();
    const int tw = static_cast<int>(impl_->texture.getWidth()), th = static_cast<int>(impl_->texture.getHeight());
    const double x_left = impl_->X[0][0], y_top = impl_->X[0][1];
    const double pitch = (impl_->X[1][0] - impl_->X[0][0]) / (tw - 1);  // metres per texture pixel
    const unsigned char* tex = impl_->texture.bitmap;
    for (int V = 0; V < rh * s; ++V) {
      unsigned char* row = hi_d[V];
      for (int U = 0; U < rw * s; ++U) {
        const Eigen::Vector2d xi((U + x0 * s - off) / s - camera.u0(), (V + y0 * s - off) / s - camera.v0());
        const Eigen::Vector2d xu = distorted ? camera.undistortCentered(xi) : xi;
        const Eigen::Vector3d w = Hinv * Eigen::Vector3d(xu.x() / camera.fx(), xu.y() / camera.fy(), 1.0);
        row[U] = o.background;
        if (!(w.z() > 0)) continue;  // the plane behind the camera along this ray
        const double j = (w.x() / w.z() - x_left) / pitch, i = (y_top - w.y() / w.z()) / pitch;
        if (!(j >= -0.5 && j <= tw - 0.5 && i >= -0.5 && i <= th - 0.5)) continue;
        const double jc = std::clamp(j, 0.0, tw - 1.0), ic = std::clamp(i, 0.0, th - 1.0);
        const int j0 = std::min(static_cast<int>(jc), tw - 2), i0 = std::min(static_cast<int>(ic), th - 2);
        const double a = jc - j0, b = ic - i0;
        const unsigned char* t0 = tex + static_cast<std::ptrdiff_t>(i0) * tw + j0;
        const double val = (1 - a) * (1 - b) * t0[0] + a * (1 - b) * t0[1] + (1 - a) * b * t0[tw] + a * b * t0[tw + 1];
        row[U] = static_cast<unsigned char>(val + 0.5);  // NOLINT(bugprone-incorrect-roundings): val in [0, 255]
      }
    }
  } else if (visible) {
    // Reference: vpImageSimulator renders the pinhole view on a canvas, then the distortion remap.
    // Canvas: the undistorted box, 2 px of margin; canvas index C has low-res centred coordinate (C - off) / s + c0.
    const double cu0 = std::floor(box_u.min().x()) - 2, cv0 = std::floor(box_u.min().y()) - 2;
    const int cw = static_cast<int>(std::ceil(box_u.max().x()) + 2 - cu0), ch = static_cast<int>(std::ceil(box_u.max().y()) + 2 - cv0);
    const vpCameraParameters cam_hi(camera.fx() * s, camera.fy() * s, -cu0 * s + off, -cv0 * s + off);
    vpImage<unsigned char> hi(static_cast<unsigned>(ch * s), static_cast<unsigned>(cw * s), o.background);
    vpImageSimulator sim;
    sim.setInterpolationType(vpImageSimulator::BILINEAR_INTERPOLATION);
    sim.init(impl_->texture, const_cast<vpColVector*>(impl_->X));
    sim.setCameraPosition(visp::toVisp(cMo));
    sim.getImage(hi, cam_hi);
    // Each high-res output pixel samples the pinhole canvas at its undistorted place (bilinear).
    const int hw = static_cast<int>(hi.getWidth()), hh = static_cast<int>(hi.getHeight());
    for (int V = 0; V < rh * s; ++V) {
      for (int U = 0; U < rw * s; ++U) {
        const Eigen::Vector2d xi((U + x0 * s - off) / s - camera.u0(), (V + y0 * s - off) / s - camera.v0());
        const Eigen::Vector2d xu = distorted ? camera.undistortCentered(xi) : xi;
        const double fu = (xu.x() - cu0) * s + off, fv = (xu.y() - cv0) * s + off;
        const int iu = static_cast<int>(std::floor(fu)), iv = static_cast<int>(std::floor(fv));
        if (iu < 0 || iv < 0 || iu + 1 >= hw || iv + 1 >= hh) {
          hi_d[V][U] = o.background;
          continue;
        }
        const double a = fu - iu, b = fv - iv;
        const double val = (1 - a) * (1 - b) * hi[iv][iu] + a * (1 - b) * hi[iv][iu + 1] + (1 - a) * b * hi[iv + 1][iu] + a * b * hi[iv + 1][iu + 1];
        hi_d[V][U] = static_cast<unsigned char>(val + 0.5);  // NOLINT(bugprone-incorrect-roundings): val in [0, 255]
      }
    }
  }
  // Area average of s x s blocks and exposure (the background outside the rendered region); then
  // blur and noise only when asked for.
  const bool post = o.blur_sigma_px > 0 || o.noise_sigma > 0;
  const double scale = o.exposure / (s * s);
  const double g_bg = o.background * o.exposure;
  vpImage<unsigned char> I(static_cast<unsigned>(H), static_cast<unsigned>(W),
                           static_cast<unsigned char>(std::lround(std::min(g_bg, 255.0))));
  cv::Mat out;
  if (post) out = cv::Mat(H, W, CV_32F, cv::Scalar(g_bg));
  for (int v = 0; v < rh; ++v) {
    for (int u = 0; u < rw; ++u) {
      int acc = 0;
      for (int dv = 0; dv < s; ++dv) {
        const unsigned char* row = hi_d[v * s + dv] + static_cast<std::ptrdiff_t>(u) * s;
        for (int du = 0; du < s; ++du) acc += row[du];
      }
      const double g = acc * scale;
      if (post) out.at<float>(v + y0, u + x0) = static_cast<float>(g);
      else I[v + y0][u + x0] = static_cast<unsigned char>(std::min(g, 255.0) + 0.5);  // NOLINT(bugprone-incorrect-roundings): g >= 0
    }
  }
  if (post) {
    if (o.blur_sigma_px > 0) cv::GaussianBlur(out, out, cv::Size(0, 0), o.blur_sigma_px);
    if (o.noise_sigma > 0) {
      cv::RNG rng(o.seed);  // seeded: the same options give the same image
      cv::Mat noise(H, W, CV_32F);
      rng.fill(noise, cv::RNG::NORMAL, 0.0, o.noise_sigma);
      out += noise;
    }
    cv::Mat gray(H, W, CV_8U, I.bitmap);  // rounds to nearest and saturates to 0..255, in place in I
    out.convertTo(gray, CV_8U);
  }
  return I;
}

}  // namespace asv
