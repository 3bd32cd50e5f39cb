// SPDX-License-Identifier: GPL-2.0-or-later
#include "vision/renderer.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>
#include <vector>
#include <opencv2/imgproc.hpp>
#include <visp3/core/vpImageConvert.h>
#include <visp3/robot/vpImageSimulator.h>

#include "geometry/error.h"
#include "geometry/visp_bridge.h"

namespace asv {

namespace {
struct View;
struct Accumulator;
}  // namespace

struct TagRenderer::Impl {
  vpImage<unsigned char> texture;
  vpColVector X[4];
  /// The time average of the renders at `poses` (one pose: the plain render), post-processed once.
  vpImage<unsigned char> render(const CameraModel& camera, const std::vector<Pose>& poses, const RenderOptions& o) const;
  /// The samples' contributions into the accumulator: each pixel's ray meets the plane directly,
  /// or (the reference) vpImageSimulator's pinhole render of each sample remapped.
  void direct(const CameraModel& camera, const std::vector<Pose>& poses, const std::vector<View>& views, bool distorted, const RenderOptions& o,
              Accumulator& A) const;
  void reference(const CameraModel& camera, const std::vector<Pose>& poses, const std::vector<View>& views, bool distorted, const RenderOptions& o,
                 Accumulator& A) const;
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

namespace {
// Where one pose's tag lands: its output region in whole low-res pixels [x0, x1) x [y0, y1) and its
// undistorted (pinhole) box, the vpImageSimulator canvas.
struct View {
  bool visible = false;
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  Eigen::AlignedBox2d box_u;
};

// `extent`: the undistorted extent of the whole image, which bounds the canvas (the whole extent
// when the tag crosses the camera plane and its projection is unbounded). Coordinates are low-res
// pixels from the principal point.
View viewOf(const CameraModel& camera, const vpColVector (&X)[4], const Eigen::AlignedBox2d& extent, const Pose& cMo) {
  const int W = camera.width(), H = camera.height();
  // Nothing to draw when the printed face is turned away from the camera or the whole tag is behind
  // it (vpImageSimulator 3.5 also crashes on some of those poses), nor when its plane passes within
  // a nanometre of the camera centre: seen edge-on it has no area, and its homography is singular
  // (a motion through that plane has a sample there; it drew garbage).
  bool in_front = false;
  for (int i = 0; i < 4; ++i) in_front = in_front || cMo.act(Eigen::Vector3d(X[i][0], X[i][1], 0)).z() > 0;
  const bool facing = cMo.q.rotate(Eigen::Vector3d::UnitZ()).dot(-cMo.t) > 1e-9;
  Eigen::AlignedBox2d box_u, box_d;  // the tag's projection, undistorted and distorted
  bool bounded = true;
  constexpr int kEdgeSamples = 16;   // a straight edge bends under distortion: sample it
  for (int e = 0; e < 4 && bounded; ++e) {
    const Eigen::Vector3d A(X[e][0], X[e][1], 0), B(X[(e + 1) % 4][0], X[(e + 1) % 4][1], 0);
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
  View v;
  v.box_u = box_u.intersection(extent);
  // 2 px of margin for the bilinear footprint.
  v.x0 = std::max(0, static_cast<int>(std::floor(box_d.min().x() + camera.u0())) - 2);
  v.y0 = std::max(0, static_cast<int>(std::floor(box_d.min().y() + camera.v0())) - 2);
  v.x1 = std::min(W, static_cast<int>(std::ceil(box_d.max().x() + camera.u0())) + 3);
  v.y1 = std::min(H, static_cast<int>(std::ceil(box_d.max().y() + camera.v0())) + 3);
  v.visible = in_front && facing && !v.box_u.isEmpty() && v.x1 > v.x0 && v.y1 > v.y0;
  return v;
}

void checkMotionOptions(const RenderOptions& o) {
  if (!std::isfinite(o.motion_step_px) || !(o.motion_step_px > 0)) {
    throw InputError("TagRenderer: motion_step_px must be a finite number of pixels > 0, got " + std::to_string(o.motion_step_px));
  }
  if (o.motion_samples_max < 1 || o.motion_samples_max > 64) {
    throw InputError("TagRenderer: motion_samples_max must be 1..64, got " + std::to_string(o.motion_samples_max));
  }
}
}  // namespace

vpImage<unsigned char> TagRenderer::render(const CameraModel& camera, const Pose& cMo, const RenderOptions& o) const {
  return impl_->render(camera, {cMo}, o);
}

vpImage<unsigned char> TagRenderer::render(const CameraModel& camera, const Pose& cMo_open, const Pose& cMo_close, const RenderOptions& o) const {
  return impl_->render(camera, motionSamples(camera, cMo_open, cMo_close, o), o);
}

std::vector<Pose> TagRenderer::motionSamples(const CameraModel& camera, const Pose& cMo_open, const Pose& cMo_close, const RenderOptions& o) const {
  checkMotionOptions(o);
  const bool same = cMo_open.q.wxyz() == cMo_close.q.wxyz() && cMo_open.t == cMo_close.t;
  int n = 1;
  if (!same) {
    double d = 0;
    bool projected = true;
    for (int i = 0; i < 4 && projected; ++i) {
      const Eigen::Vector3d P(impl_->X[i][0], impl_->X[i][1], 0);
      Eigen::Vector2d a, b;
      projected = camera.project(cMo_open.act(P), a) && camera.project(cMo_close.act(P), b);
      if (projected) d = std::max(d, (b - a).norm());
    }
    if (!projected) n = o.motion_samples_max;
    else if (d > o.motion_step_px) n = static_cast<int>(std::min(std::ceil(d / o.motion_step_px) + 1, double(o.motion_samples_max)));
  }
  std::vector<Pose> poses;
  poses.reserve(static_cast<std::size_t>(n));
  poses.push_back(cMo_open);
  // The ends exactly as given; the samples between evenly spaced in time.
  for (int k = 1; k + 1 < n; ++k) poses.push_back(interpolate(cMo_open, cMo_close, double(k) / (n - 1)));
  if (n > 1) poses.push_back(cMo_close);
  return poses;
}

namespace {

// 16 bits hold a pixel's sum: at most 2 (64 - 1) x 255, and every partial sum lies between 0 and
// that (a sample replaces a background by a value in 0..255); half the memory traffic of int.
using Acc = std::uint16_t;

/// The rendered region and its accumulator: per high-res pixel (s x s per low-res pixel of
/// [x0, x1) x [y0, y1)), the weighted sum over the samples of their rounded texture values. It
/// starts at the background (times the total weight) and each sample adds its difference to the
/// background inside its own region, so a sample costs only its own region and one sample gives
/// exactly the single-pose render's values. Low-res coordinate x covers [x - 0.5, x + 0.5];
/// high-res index U has its centre at U / s - (s - 1) / (2 s).
struct Accumulator {
  int s = 1, x0 = 0, y0 = 0, rw = 0, rh = 0, hw = 0, hh = 0;
  double off = 0;
  std::vector<Acc> acc;
  Acc* row(int V) { return acc.data() + static_cast<std::ptrdiff_t>(V) * hw; }
  const Acc* row(int V) const { return acc.data() + static_cast<std::ptrdiff_t>(V) * hw; }
};

/// The undistorted extent of the whole image (low-res px from the principal point), bounded by the
/// fold of a lens that folds inside the image (it has no undistorted point there).
Eigen::AlignedBox2d imageExtent(const CameraModel& camera, bool distorted) {
  const int W = camera.width(), H = camera.height();
  Eigen::AlignedBox2d extent;
  bool folded = false;
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(0, 0), Eigen::Vector2d(W, 0), Eigen::Vector2d(0, H), Eigen::Vector2d(W, H),
                                   Eigen::Vector2d(0.5 * W, 0), Eigen::Vector2d(0.5 * W, H), Eigen::Vector2d(0, 0.5 * H), Eigen::Vector2d(W, 0.5 * H)}) {
    const Eigen::Vector2d xi(p.x() - 0.5 - camera.u0(), p.y() - 0.5 - camera.v0());
    const Eigen::Vector2d xu = distorted ? camera.undistortCentered(xi) : xi;
    if (xu.allFinite()) extent.extend(xu);
    folded = folded || !xu.allFinite();
  }
  if (folded) {
    const double r = camera.lens().foldRadius();
    extent.extend(Eigen::Vector2d(-r * camera.fx(), -r * camera.fy()));
    extent.extend(Eigen::Vector2d(r * camera.fx(), r * camera.fy()));
  }
  return extent;
}

/// One time sample of the direct path: the camera ray -> plane point map (or, with several
/// samples, -> texel), the sample's region in high-res pixels of the accumulator, its weight.
struct Plane {
  Eigen::Matrix3d Hinv;
  int U0, U1, V0, V1;
  int weight;
};

/// The texture, where the direct path samples it: its size, its top-left corner on the plane, its pitch.
struct Texture {
  const unsigned char* tex;
  int tw, th;
  double x_left, y_top, pitch;
  int background;
  /// One sample's contribution along `ray`: its weight times the texture value less the
  /// background. `single`: the plane point's division as the single-pose renderer always did it
  /// (bit-identical output); else the homography already maps to texels.
  template <bool single>
  int lookup(const Plane& p, const Eigen::Vector3d& ray) const {
    const Eigen::Vector3d w = p.Hinv * ray;
    if (!(w.z() > 0)) return 0;  // the plane behind the camera along this ray: background
    double j, i;
    if constexpr (single) {
      j = (w.x() / w.z() - x_left) / pitch;
      i = (y_top - w.y() / w.z()) / pitch;
    } else {
      const double iz = 1.0 / w.z();
      j = w.x() * iz;
      i = w.y() * iz;
    }
    if (!(j >= -0.5 && j <= tw - 0.5 && i >= -0.5 && i <= th - 0.5)) return 0;
    const double jc = std::clamp(j, 0.0, tw - 1.0), ic = std::clamp(i, 0.0, th - 1.0);
    const int j0 = std::min(static_cast<int>(jc), tw - 2), i0 = std::min(static_cast<int>(ic), th - 2);
    const double a = jc - j0, b = ic - i0;
    const unsigned char* t0 = tex + static_cast<std::ptrdiff_t>(i0) * tw + j0;
    const double val = (1 - a) * (1 - b) * t0[0] + a * (1 - b) * t0[1] + (1 - a) * b * t0[tw] + a * b * t0[tw + 1];
    return p.weight * (static_cast<int>(val + 0.5) - background);  // NOLINT(bugprone-incorrect-roundings): val in [0, 255]
  }
};

/// Every high-res pixel's ray (undistorted exactly, once for all samples) through the samples
/// whose region holds it. Compiled for one pose apart (its region is the whole accumulator, no
/// per-sample bookkeeping): the single-pose render keeps its speed.
template <bool single>
void sweep(const CameraModel& camera, bool distorted, const Texture& t, const std::vector<Plane>& planes, Accumulator& A) {
  std::vector<const Plane*> active;  // the samples whose region holds the current row
  active.reserve(planes.size());
  const int s = A.s;
  for (int V = 0; V < A.hh; ++V) {
    active.clear();
    int U_begin = A.hw, U_end = 0;
    for (const Plane& p : planes) {
      if (V < p.V0 || V >= p.V1) continue;
      active.push_back(&p);
      U_begin = std::min(U_begin, p.U0), U_end = std::max(U_end, p.U1);
    }
    Acc* row = A.row(V);
    for (int U = U_begin; U < U_end; ++U) {
      const Eigen::Vector2d xi((U + A.x0 * s - A.off) / s - camera.u0(), (V + A.y0 * s - A.off) / s - camera.v0());
      const Eigen::Vector2d xu = distorted ? camera.undistortCentered(xi) : xi;
      const Eigen::Vector3d ray(xu.x() / camera.fx(), xu.y() / camera.fy(), 1.0);
      int sum = row[U];
      if constexpr (single) {
        sum += t.lookup<true>(planes.front(), ray);
      } else {
        for (const Plane* p : active) {
          if (U >= p->U0 && U < p->U1) sum += t.lookup<false>(*p, ray);
        }
      }
      row[U] = static_cast<Acc>(sum);
    }
  }
}

/// Area average of s x s blocks and of the samples, and exposure (the background outside the
/// rendered region); then blur and noise only when asked for.
vpImage<unsigned char> develop(const Accumulator& A, int W, int H, int total_weight, const RenderOptions& o) {
  const int s = A.s;
  const bool post = o.blur_sigma_px > 0 || o.noise_sigma > 0;
  const double scale = o.exposure / (s * s * total_weight);
  const double g_bg = o.background * o.exposure;
  vpImage<unsigned char> I(static_cast<unsigned>(H), static_cast<unsigned>(W), static_cast<unsigned char>(std::lround(std::min(g_bg, 255.0))));
  cv::Mat out;
  if (post) out = cv::Mat(H, W, CV_32F, cv::Scalar(g_bg));
  for (int v = 0; v < A.rh; ++v) {
    for (int u = 0; u < A.rw; ++u) {
      int sum = 0;
      for (int dv = 0; dv < s; ++dv) {
        const Acc* row = A.row(v * s + dv) + static_cast<std::ptrdiff_t>(u) * s;
        for (int du = 0; du < s; ++du) sum += row[du];
      }
      const double g = sum * scale;
      if (post) out.at<float>(v + A.y0, u + A.x0) = static_cast<float>(g);
      else I[v + A.y0][u + A.x0] = static_cast<unsigned char>(std::min(g, 255.0) + 0.5);  // NOLINT(bugprone-incorrect-roundings): g >= 0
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

/// Time weights: the trapezoid rule over samples that include both ends (half weight at each end),
/// so that the smear spans exactly the motion; equal weights would widen it by n / (n - 1).
int timeWeight(int k, int n) { return n == 1 || k == 0 || k == n - 1 ? 1 : 2; }

}  // namespace

void TagRenderer::Impl::direct(const CameraModel& camera, const std::vector<Pose>& poses, const std::vector<View>& views, bool distorted,
                               const RenderOptions& o, Accumulator& A) const {
  // Each high-res output pixel's ray meets the target plane through the inverse of the plane's
  // homography H = [r1 r2 t]; the texture is sampled bilinearly there. A single pose keeps the
  // plane-to-texel division of the original single-pose renderer, so that its output stays
  // bit-identical; several samples fold the texel pitch and origin into the homography, one
  // division per sample and pixel instead of four (a fifth off a 3 px blur's time). Both give the
  // same w.z (the fold leaves the third row alone).
  const int tw = static_cast<int>(texture.getWidth()), th = static_cast<int>(texture.getHeight());
  const Texture t{texture.bitmap, tw, th, X[0][0], X[0][1], (X[1][0] - X[0][0]) / (tw - 1), o.background};
  const int n = static_cast<int>(poses.size()), s = A.s;
  Eigen::Matrix3d to_texel;  // plane (x, y, 1) -> texel (j, i, 1)
  to_texel << 1 / t.pitch, 0, -t.x_left / t.pitch, 0, -1 / t.pitch, t.y_top / t.pitch, 0, 0, 1;
  std::vector<Plane> planes;
  planes.reserve(poses.size());
  for (int k = 0; k < n; ++k) {
    const View& v = views[static_cast<std::size_t>(k)];
    if (!v.visible) continue;
    const Pose& cMo = poses[static_cast<std::size_t>(k)];
    const Eigen::Matrix3d R = cMo.rotation();
    Eigen::Matrix3d Hm;
    Hm << R.col(0), R.col(1), cMo.t;
    const Eigen::Matrix3d Hinv = Hm.inverse();
    planes.push_back({n == 1 ? Hinv : Eigen::Matrix3d(to_texel * Hinv), (v.x0 - A.x0) * s, (v.x1 - A.x0) * s, (v.y0 - A.y0) * s, (v.y1 - A.y0) * s,
                      timeWeight(k, n)});
  }
  if (n == 1) sweep<true>(camera, distorted, t, planes, A);
  else sweep<false>(camera, distorted, t, planes, A);
}

void TagRenderer::Impl::reference(const CameraModel& camera, const std::vector<Pose>& poses, const std::vector<View>& views, bool distorted,
                                  const RenderOptions& o, Accumulator& A) const {
  // Per sample, vpImageSimulator renders the pinhole view on a canvas, then the distortion remap.
  // Canvas: the sample's undistorted box, 2 px of margin; canvas index C has low-res centred
  // coordinate (C - off) / s + c0.
  const int s = A.s, n = static_cast<int>(poses.size());
  const double off = A.off;
  vpImageSimulator sim;
  sim.setInterpolationType(vpImageSimulator::BILINEAR_INTERPOLATION);
  sim.init(texture, const_cast<vpColVector*>(X));
  for (int k = 0; k < n; ++k) {
    const View& v = views[static_cast<std::size_t>(k)];
    if (!v.visible) continue;
    const double cu0 = std::floor(v.box_u.min().x()) - 2, cv0 = std::floor(v.box_u.min().y()) - 2;
    const int cw = static_cast<int>(std::ceil(v.box_u.max().x()) + 2 - cu0), ch = static_cast<int>(std::ceil(v.box_u.max().y()) + 2 - cv0);
    const vpCameraParameters cam_hi(camera.fx() * s, camera.fy() * s, -cu0 * s + off, -cv0 * s + off);
    vpImage<unsigned char> hi(static_cast<unsigned>(ch * s), static_cast<unsigned>(cw * s), o.background);
    sim.setCameraPosition(visp::toVisp(poses[static_cast<std::size_t>(k)]));
    sim.getImage(hi, cam_hi);
    // Each high-res pixel of the sample's region samples the pinhole canvas at its undistorted place (bilinear).
    const int cw_hi = static_cast<int>(hi.getWidth()), ch_hi = static_cast<int>(hi.getHeight()), w = timeWeight(k, n);
    for (int V = v.y0 * s; V < v.y1 * s; ++V) {
      Acc* row = A.row(V - A.y0 * s);
      for (int U = v.x0 * s; U < v.x1 * s; ++U) {  // the image's high-res index
        const Eigen::Vector2d xi((U - off) / s - camera.u0(), (V - off) / s - camera.v0());
        const Eigen::Vector2d xu = distorted ? camera.undistortCentered(xi) : xi;
        const double fu = (xu.x() - cu0) * s + off, fv = (xu.y() - cv0) * s + off;
        if (!std::isfinite(fu) || !std::isfinite(fv)) continue;  // past a lens's fold: background
        const int iu = static_cast<int>(std::floor(fu)), iv = static_cast<int>(std::floor(fv));
        if (iu < 0 || iv < 0 || iu + 1 >= cw_hi || iv + 1 >= ch_hi) continue;  // background
        const double a = fu - iu, b = fv - iv;
        const double val = (1 - a) * (1 - b) * hi[iv][iu] + a * (1 - b) * hi[iv][iu + 1] + (1 - a) * b * hi[iv + 1][iu] + a * b * hi[iv + 1][iu + 1];
        row[U - A.x0 * s] = static_cast<Acc>(row[U - A.x0 * s] + w * (static_cast<int>(val + 0.5) - o.background));  // NOLINT(bugprone-incorrect-roundings): val in [0, 255]
      }
    }
  }
}

vpImage<unsigned char> TagRenderer::Impl::render(const CameraModel& camera, const std::vector<Pose>& poses, const RenderOptions& o) const {
  if (camera.width() <= 0 || camera.height() <= 0) throw InputError("TagRenderer: the camera needs an image size");
  if (o.supersample < 1 || o.supersample > 4) throw InputError("TagRenderer: supersample must be 1..4");
  const int s = o.supersample, W = camera.width(), H = camera.height(), n = static_cast<int>(poses.size());
  const int total_weight = n == 1 ? 1 : 2 * (n - 1);
  const bool distorted = camera.k() != 0.0 || camera.hasLens();  // a lens's inverse is NaN past its fold: background there
  // Only the part of the image the tag covers is rendered, for a motion the union of the samples'
  // regions; the rest of the image is background.
  const Eigen::AlignedBox2d extent = imageExtent(camera, distorted);
  std::vector<View> views;
  views.reserve(poses.size());
  int x0 = W, y0 = H, x1 = 0, y1 = 0;
  for (const Pose& cMo : poses) {
    views.push_back(viewOf(camera, X, extent, cMo));
    const View& v = views.back();
    if (!v.visible) continue;
    x0 = std::min(x0, v.x0), y0 = std::min(y0, v.y0), x1 = std::max(x1, v.x1), y1 = std::max(y1, v.y1);
  }
  const bool visible = x1 > x0 && y1 > y0;
  Accumulator A;
  A.s = s;
  A.x0 = x0;
  A.y0 = y0;
  A.off = 0.5 * (s - 1);
  A.rw = visible ? x1 - x0 : 0;
  A.rh = visible ? y1 - y0 : 0;
  A.hw = A.rw * s;
  A.hh = A.rh * s;
  A.acc.assign(static_cast<std::size_t>(A.hw) * static_cast<std::size_t>(A.hh), static_cast<Acc>(total_weight * o.background));
  if (visible && !o.reference_simulator) direct(camera, poses, views, distorted, o, A);
  else if (visible) reference(camera, poses, views, distorted, o, A);
  return develop(A, W, H, total_weight, o);
}

}  // namespace asv
