// SPDX-License-Identifier: GPL-2.0-or-later
#include "vision/scene.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "geometry/error.h"

namespace asv {

namespace {
constexpr int kTexelsPerCell = 16;  // as TagRenderer: sharp cell edges, a 1/16-cell bilinear ramp

// A tag drawn on the plane: its texture (the bitmap with its white border, kTexelsPerCell per cell)
// and where it lies.
struct PlacedTag {
  std::vector<float> ftexture;  // gray levels
  int tw = 0;                   // texture side (texels)
  double pitch = 0, inv_pitch = 0, h = 0;  // metres per texel; the corner texels' centres at +-h
  double half = 0;              // half the outer side (white border included)
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double c = 1, s = 0;          // cos, sin of the yaw
  double size = 0;
};

PlacedTag makeTag(apriltag_family_t* family, int id, double size_m, const Eigen::Vector2d& centre, double yaw) {
  PlacedTag t;
  image_u8_t* bitmap = apriltag_to_image(family, id);
  const int cells = bitmap->width, black = family->width_at_border;
  t.tw = cells * kTexelsPerCell;
  t.ftexture.resize(static_cast<std::size_t>(t.tw) * static_cast<std::size_t>(t.tw));
  for (int r = 0; r < t.tw; ++r)
    for (int col = 0; col < t.tw; ++col) {
      const int cell = (r / kTexelsPerCell) * bitmap->stride + col / kTexelsPerCell;
      t.ftexture[static_cast<std::size_t>(r) * static_cast<std::size_t>(t.tw) + static_cast<std::size_t>(col)] = static_cast<float>(bitmap->buf[cell]);
    }
  image_u8_destroy(bitmap);
  t.pitch = size_m / (black * kTexelsPerCell);
  t.inv_pitch = 1.0 / t.pitch;
  t.h = 0.5 * size_m * (t.tw - 1.0) / (black * kTexelsPerCell);
  t.half = 0.5 * size_m * cells / black;
  t.centre = centre;
  t.c = std::cos(yaw);
  t.s = std::sin(yaw);
  t.size = size_m;
  return t;
}

// A gaussian N(0, 1) field the frames' noise is cut from, one for the process (built on first use):
// 2048 x 2048 floats; a frame's noise is the field shifted by an offset its seed picks.
constexpr int kNoiseSide = 2048;
const cv::Mat& noiseBank() {
  static const cv::Mat bank = [] {
    cv::Mat n(kNoiseSide, kNoiseSide, CV_32F);
    cv::RNG rng(0x5eed);
    rng.fill(n, cv::RNG::NORMAL, 0.0, 1.0);
    return n;
  }();
  return bank;
}

// Scratch buffers of a render.
struct Scratch {
  std::vector<float> acc, px, py, tj, ti, val, radiance, sensor, x2;  // px .. val, sensor: one row
  std::vector<unsigned char> hit, on, covered;
  std::vector<Eigen::AlignedBox2i> boxes;  // each tag's box in grid samples, for the current pose sample
  struct Row {
    int V = 0, count = 0;
    std::size_t offset = 0;
  };
  std::vector<Row> rows;       // the rows of samples drawn
  std::vector<int> cols;       // a mask's: each drawn sample's column, row after row
  std::vector<float> gxr, gkx2;  // their rays, gathered
  std::vector<float> lx, ly, lz;  // a lens camera's: each drawn sample's ray (x, y, z), z = 0 where it has none
  std::vector<double> lu, lv, lnx, lny;  // one row's pixels and rays, for the lens's inverse
  std::vector<std::uint8_t> lok;
  std::vector<int> scattered_cols;  // a mask row's pixels outside runs, for the sensor
  std::vector<float> scattered_rad;
  std::vector<float> gx2, gnoise;   // one row's vignetting radii and noise, gathered for the sensor
};
template <class T>
cv::Mat view(std::vector<T>& v, int rows, int cols, int type) {
  const std::size_t need = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  if (v.size() < need) v.resize(need);
  return cv::Mat(rows, cols, type, v.data());
}

/// A tag's placement on the table, in floats: rotation (c, s), centre, half of its textured side h,
/// texels per metre, half of its black square, the last texel.
struct TagFrame {
  float c, s, cx, cy, h, ip, half, last;
};
/// For samples [U0, U1) of a row: each plane point's texel in the tag (clamped) and whether the
/// sample sees the tag (its ray meets the plane, no earlier tag covers it, it falls on the tag).
/// Separate buffers (restrict parameters) and no branch: the loop vectorises.
void tagTexels(const float* __restrict px, const float* __restrict py, const unsigned char* __restrict hit, const unsigned char* __restrict covered,
               float* __restrict tj, float* __restrict ti, unsigned char* __restrict on, int U0, int U1, const TagFrame& t) {
  for (int U = U0; U < U1; ++U) {
    const float dx = px[U] - t.cx, dy = py[U] - t.cy;
    const float tx = t.c * dx + t.s * dy, ty = -t.s * dx + t.c * dy;
    tj[U] = std::min(std::max((tx + t.h) * t.ip, 0.0f), t.last);
    ti[U] = std::min(std::max((t.h - ty) * t.ip, 0.0f), t.last);
    on[U] = static_cast<unsigned char>(static_cast<int>(hit[U] != 0) & static_cast<int>(covered[U] == 0) & static_cast<int>(std::abs(tx) <= t.half) &
                                       static_cast<int>(std::abs(ty) <= t.half));
  }
}
/// The bounds of a row's mosaic texels: lowest and highest j and i. Empty (min above max) when no
/// sample's ray meets the plane.
struct TexelBounds {
  float jmin, jmax, imin, imax;
};
/// Each sample's texel (j, i) in the tiled mosaic, unwrapped and held within +-1e6, from its plane
/// point (px, py) by the affine map (t00, t02; t11, t12), and the bounds of the texels of the samples
/// whose ray meets the plane (hit). Restrict and branch-free: the loops vectorise.
TexelBounds mosaicTexels(const float* __restrict px, const float* __restrict py, const unsigned char* __restrict hit, float* __restrict tj,
                         float* __restrict ti, int cnt, float t00, float t02, float t11, float t12) {
  for (int U = 0; U < cnt; ++U) {
    tj[U] = std::min(std::max(t00 * px[U] + t02, -1e6f), 1e6f);
    ti[U] = std::min(std::max(t11 * py[U] + t12, -1e6f), 1e6f);
  }
  // The bounds in 8 lanes (a float min/max reduction does not vectorise without finite-math-only;
  // lanes of selects do), a miss pushed out of them: |texel| + kBig rounds to kBig, so a row
  // without a hit keeps the empty bounds (kBig, -kBig).
  constexpr float kBig = 3e38f;
  constexpr int kLanes = 8;
  float lo_j[kLanes], hi_j[kLanes], lo_i[kLanes], hi_i[kLanes];
  for (int l = 0; l < kLanes; ++l) lo_j[l] = lo_i[l] = kBig, hi_j[l] = hi_i[l] = -kBig;
  const auto take = [&](int l, int U) {
    const float off = static_cast<float>(hit[U] == 0) * kBig;
    const float jl = tj[U] + off, jh = tj[U] - off, il = ti[U] + off, ih = ti[U] - off;
    lo_j[l] = jl < lo_j[l] ? jl : lo_j[l];
    hi_j[l] = jh > hi_j[l] ? jh : hi_j[l];
    lo_i[l] = il < lo_i[l] ? il : lo_i[l];
    hi_i[l] = ih > hi_i[l] ? ih : hi_i[l];
  };
  int U = 0;
  for (; U + kLanes <= cnt; U += kLanes)
    for (int l = 0; l < kLanes; ++l) take(l, U + l);
  for (; U < cnt; ++U) take(0, U);
  TexelBounds b{kBig, -kBig, kBig, -kBig};
  for (int l = 0; l < kLanes; ++l) {
    b.jmin = std::min(b.jmin, lo_j[l]);
    b.jmax = std::max(b.jmax, hi_j[l]);
    b.imin = std::min(b.imin, lo_i[l]);
    b.imax = std::max(b.imax, hi_i[l]);
  }
  return b;
}
/// A mask's rows of samples (one sample per pixel): each row of the grid [bx0, bx0 + gw) x
/// [by0, by0 + gh) with a pixel in the set (scratch.rows), the columns U of its pixels
/// (scratch.cols) and their rays gathered (scratch.gxr, gkx2, from the grid's xr and kx2). Returns
/// the number of samples.
std::size_t gatherMaskRows(const PixelMask& mask, int bx0, int by0, int gw, int gh, const std::vector<float>& xr, const std::vector<float>& kx2,
                           Scratch& scratch) {
  std::size_t total = 0;
  // Branch-free: each column is written, and kept (the count moves on) where the mask is set.
  scratch.cols.resize(static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh) + 1);
  int* const cols = scratch.cols.data();
  for (int V = 0; V < gh; ++V) {
    const unsigned char* on = mask.on.data() + static_cast<std::ptrdiff_t>(by0 + V - mask.y0) * mask.width + (bx0 - mask.x0);
    const std::size_t before = total;
    // Eight bytes at a time: most of a sparse mask's words are empty.
    int U = 0;
    for (; U + 8 <= gw; U += 8) {
      std::uint64_t word;
      std::memcpy(&word, on + U, sizeof word);
      if (word == 0) continue;
      for (int j = U; j < U + 8; ++j) {
        cols[total] = j;
        total += on[j] != 0;
      }
    }
    for (; U < gw; ++U) {
      cols[total] = U;
      total += on[U] != 0;
    }
    if (total > before) scratch.rows.push_back(Scratch::Row{V, static_cast<int>(total - before), before});
  }
  scratch.gxr.resize(total);
  scratch.gkx2.resize(total);
  for (std::size_t i = 0; i < total; ++i) {
    scratch.gxr[i] = xr[static_cast<std::size_t>(scratch.cols[i])];
    scratch.gkx2[i] = kx2[static_cast<std::size_t>(scratch.cols[i])];
  }
  return total;
}

/// The plane points of rays (x, y, z) through Hinv (camera ray -> plane point), and whether each
/// ray meets the plane (z > 0 and in front): the general form of the paper camera's row loop.
void planePoints(const float* __restrict x, const float* __restrict y, const float* __restrict z, const Eigen::Matrix3f& Hinv, int n,
                 float* __restrict px, float* __restrict py, unsigned char* __restrict hit) {
  const float h00 = Hinv(0, 0), h01 = Hinv(0, 1), h02 = Hinv(0, 2), h10 = Hinv(1, 0), h11 = Hinv(1, 1), h12 = Hinv(1, 2);
  const float h20 = Hinv(2, 0), h21 = Hinv(2, 1), h22 = Hinv(2, 2);
  for (int U = 0; U < n; ++U) {
    const float wx = h00 * x[U] + h01 * y[U] + h02 * z[U], wy = h10 * x[U] + h11 * y[U] + h12 * z[U];
    const float wz = h20 * x[U] + h21 * y[U] + h22 * z[U];
    const bool h = z[U] > 0 && wz > 0;
    const float iz = 1.0f / (h ? wz : 1.0f);
    px[U] = h ? wx * iz : 0.0f;
    py[U] = h ? wy * iz : 0.0f;
    hit[U] = h ? 1 : 0;
  }
}

/// A lens camera's rays, which do not separate into columns and rows as the paper's do: each drawn
/// sample's undistorted normalised ray through the lens's inverse, one row at a time, into
/// scratch.lx/ly/lz at the rows' offsets. A sample whose pixel the lens cannot invert (past its
/// fold) gets z = 0, and sees the far wall.
void lensRays(const CameraModel& cam, int bx0, int by0, int d, double step, bool masked, Scratch& scratch) {
  std::size_t total = 0;
  for (const Scratch::Row& row : scratch.rows) total = std::max(total, row.offset + static_cast<std::size_t>(row.count));
  for (std::vector<float>* v : {&scratch.lx, &scratch.ly, &scratch.lz}) v->resize(total);
  for (const Scratch::Row& row : scratch.rows) {
    const auto cnt = static_cast<std::size_t>(row.count);
    for (std::vector<double>* v : {&scratch.lu, &scratch.lv, &scratch.lnx, &scratch.lny}) v->resize(cnt);
    scratch.lok.resize(cnt);
    const double v = by0 * d + (row.V + 0.5) * step - 0.5;
    for (std::size_t i = 0; i < cnt; ++i) {
      const int U = masked ? scratch.cols[row.offset + i] : static_cast<int>(i);
      scratch.lu[i] = bx0 * d + (U + 0.5) * step - 0.5;
      scratch.lv[i] = v;
    }
    cam.undistortToNormalizedMany(scratch.lu.data(), scratch.lv.data(), 1, cnt, scratch.lnx.data(), scratch.lny.data(), scratch.lok.data());
    for (std::size_t i = 0; i < cnt; ++i) {
      const bool ok = scratch.lok[i] != 0;
      scratch.lx[row.offset + i] = ok ? static_cast<float>(scratch.lnx[i]) : 0.0f;
      scratch.ly[row.offset + i] = ok ? static_cast<float>(scratch.lny[i]) : 0.0f;
      scratch.lz[row.offset + i] = ok ? 1.0f : 0.0f;
    }
  }
}
/// Each tag's box in the grid of samples of one pose sample: its outline projected through cMo, 2
/// samples of margin, clamped to the gw x gh grid (the whole grid for a tag whose outline does not
/// project). Sample (U, V) looks at pixel ((ox + U + 0.5) step - 0.5, (oy + V + 0.5) step - 0.5).
void tagGridBoxes(const std::vector<PlacedTag>& tags, const CameraModel& cam, const Pose& cMo, double step, int ox, int oy, int gw, int gh,
                  std::vector<Eigen::AlignedBox2i>& boxes) {
  boxes.clear();
  for (const PlacedTag& t : tags) {
    Eigen::AlignedBox2d box;
    bool bounded = true;
    for (int e = 0; e < 4 && bounded; ++e) {
      for (int i = 0; i < 8; ++i) {  // the outline, sampled: a straight edge bends under distortion
        const double sx = (e == 0 ? -1 + i / 4.0 : e == 1 ? 1 : e == 2 ? 1 - i / 4.0 : -1), sy = (e == 0 ? -1 : e == 1 ? -1 + i / 4.0 : e == 2 ? 1 : 1 - i / 4.0);
        const Eigen::Vector3d P(t.centre.x() + t.half * (t.c * sx - t.s * sy), t.centre.y() + t.half * (t.s * sx + t.c * sy), 0);
        Eigen::Vector2d uv;
        if (!cam.project(cMo.act(P), uv)) {
          bounded = false;
          break;
        }
        box.extend(uv);
      }
    }
    // In grid samples: X = (ox + U + 0.5) step - 0.5.
    const auto toU = [&](double X) { return (X + 0.5) / step - 0.5 - ox; };
    const auto toV = [&](double Y) { return (Y + 0.5) / step - 0.5 - oy; };
    const auto clampi = [](double v, int lo, int hi) { return static_cast<int>(std::clamp(v, static_cast<double>(lo), static_cast<double>(hi))); };
    boxes.emplace_back(bounded ? Eigen::Vector2i(clampi(std::floor(toU(box.min().x())) - 2, 0, gw), clampi(std::floor(toV(box.min().y())) - 2, 0, gh))
                               : Eigen::Vector2i(0, 0),
                       bounded ? Eigen::Vector2i(clampi(std::ceil(toU(box.max().x())) + 3, 0, gw), clampi(std::ceil(toV(box.max().y())) + 3, 0, gh))
                               : Eigen::Vector2i(gw, gh));
  }
}
std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// The sensor stage of one render, an output row at a time: each pixel's radiance (the sum of its
/// pose samples' weighted radiances) to a byte: the time weights averaged, the vignetting and
/// exposure gains, the noise, rounded and saturated to 8 bits. A rectangle's pixels and a mask's
/// take the same arithmetic (each pixel's terms, its vignetting radius and its noise, are gathered
/// first, then one loop computes every pixel), so a pixel's byte does not depend on which of the
/// two draws it.
class Sensor {
 public:
  /// Output pixels [x0, x1) of the image binned by d; a mask's columns are counted from bx0; rows
  /// of up to gw pixels.
  Sensor(const CameraModel& cam, int d, int x0, int x1, int bx0, int gw, float inv_weight, float vignetting, float gain, double noise_sigma,
         std::uint64_t seed, Scratch& scratch, vpImage<unsigned char>& image)
      : d_(d), x0_(x0), x1_(x1), bx0_(bx0), W_(static_cast<int>(image.getWidth())), v0_(cam.v0()), fy_(cam.fy()), inv_weight_(inv_weight),
        Vg_(vignetting), G_(gain), noisy_(noise_sigma > 0), noise_scale_(static_cast<float>(noise_sigma / d)), bank_(noiseBank()),
        scratch_(scratch), out_(image.bitmap) {
    // binning d x d averages the noise down by d (noise_scale_)
    const std::uint64_t hseed = splitmix(seed);
    ox_ = static_cast<int>(hseed & (kNoiseSide - 1));
    oy_ = static_cast<int>((hseed >> 16) & (kNoiseSide - 1));
    std::vector<float>& X2 = scratch.x2;
    X2.resize(static_cast<std::size_t>(x1 - x0));
    for (int u = x0; u < x1; ++u) {
      const double X = (u * d + 0.5 * d - 0.5 - cam.u0()) / cam.fx();
      X2[static_cast<std::size_t>(u - x0)] = static_cast<float>(X * X);
    }
    for (std::vector<float>* v : {&scratch.sensor, &scratch.gx2, &scratch.gnoise}) v->resize(static_cast<std::size_t>(gw));
  }

  /// Row v's pixels: `cnt` radiances at columns x = xfirst + i (col null) or bx0 + col[i].
  void row(int v, const float* __restrict rad, int cnt, const int* col, int xfirst) {
    const double Y = (v * d_ + 0.5 * d_ - 0.5 - v0_) / fy_;
    const float Y2 = static_cast<float>(1.0 + Y * Y);
    const float* noise_row = noisy_ ? bank_.ptr<float>((v + oy_) & (kNoiseSide - 1)) : nullptr;
    const float* const X2r = scratch_.x2.data();
    // Contiguous pixels read their terms in place (the bank's row copied only where it wraps).
    const float* x2 = scratch_.gx2.data();
    const float* nz = scratch_.gnoise.data();
    if (col) {
      float* __restrict gx = scratch_.gx2.data();
      for (int i = 0; i < cnt; ++i) gx[i] = X2r[bx0_ + col[i] - x0_];
      float* __restrict gn = scratch_.gnoise.data();
      if (noisy_)
        for (int i = 0; i < cnt; ++i) gn[i] = noise_row[(bx0_ + col[i] + ox_) & (kNoiseSide - 1)];
    } else {
      x2 = X2r + (xfirst - x0_);
      const int bu = (xfirst + ox_) & (kNoiseSide - 1);
      if (noisy_ && bu + cnt <= kNoiseSide) {
        nz = noise_row + bu;
      } else {
        // The bank's row wrapped: up to two contiguous pieces.
        for (int i = 0; noisy_ && i < cnt;) {
          const int b = (xfirst + i + ox_) & (kNoiseSide - 1), pieces = std::min(cnt - i, kNoiseSide - b);
          std::copy(noise_row + b, noise_row + b + pieces, scratch_.gnoise.data() + i);
          i += pieces;
        }
      }
    }
    // Branch-free, so that it vectorises: without vignetting Vg is 0 and the gain G * 1 exactly;
    // with one pose sample the weight is 1 exactly. The noise's test stays outside the loops.
    float* __restrict sv = scratch_.sensor.data();
    const float inv_weight = inv_weight_, Vg = Vg_, G = G_, noise_scale = noise_scale_;
    const auto exposed = [=](float radiance, float r2) { return radiance * inv_weight * (G * (1.0f - Vg * (1.0f - 1.0f / (r2 * r2)))); };  // 1 - V (1 - cos^4 theta)
    if (noisy_) {
      for (int i = 0; i < cnt; ++i) sv[i] = nz[i] * noise_scale + exposed(rad[i], Y2 + x2[i]);
    } else {
      for (int i = 0; i < cnt; ++i) sv[i] = exposed(rad[i], Y2 + x2[i]);
    }
    unsigned char* out = out_ + static_cast<std::ptrdiff_t>(v) * W_;
    if (col) {
      for (int i = 0; i < cnt; ++i) out[bx0_ + col[i]] = toByte(sv[i]);
    } else {
      for (int i = 0; i < cnt; ++i) out[xfirst + i] = toByte(sv[i]);
    }
  }

  /// A mask's row v: `count` radiances at columns bx0 + c[i], those outside [x0, x1) skipped (a
  /// mask may reach past the image's edges).
  void maskRow(int v, const float* rad, const int* c, int count) {
    const int ia = static_cast<int>(std::lower_bound(c, c + count, x0_ - bx0_) - c), ib = static_cast<int>(std::lower_bound(c, c + count, x1_ - bx0_) - c);
    // Runs of 8 or more adjacent pixels take the vectorised path, the others are gathered.
    // (Element by element: most runs are one pixel of the decimated grid, and a call per run costs more.)
    std::vector<int>& sc = scratch_.scattered_cols;
    std::vector<float>& sr = scratch_.scattered_rad;
    if (sc.size() < static_cast<std::size_t>(std::max(ib - ia, 0))) {
      sc.resize(static_cast<std::size_t>(ib - ia));
      sr.resize(static_cast<std::size_t>(ib - ia));
    }
    int scattered = 0;
    for (int i = ia; i < ib;) {
      int j = i + 1;
      while (j < ib && c[j] == c[j - 1] + 1) ++j;
      if (j - i >= 8) {
        row(v, rad + i, j - i, nullptr, bx0_ + c[i]);
      } else {
        for (int t = i; t < j; ++t, ++scattered) {
          sc[static_cast<std::size_t>(scattered)] = c[t];
          sr[static_cast<std::size_t>(scattered)] = rad[t];
        }
      }
      i = j;
    }
    if (scattered > 0) row(v, sr.data(), scattered, sc.data(), 0);
  }

 private:
  /// To nearest, ties to even (as lrint in the default rounding mode): 1.5 * 2^23 added and taken
  /// away rounds a float of magnitude < 2^22 to an integer; the conversion is then exact. Written
  /// so that it vectorises (lrint does not).
  static unsigned char toByte(float value) {
    constexpr float kRound = 12582912.0f;
    const float c = std::min(value >= -1.0f ? value : -1.0f, 256.0f);  // NaN: -1, so 0
    const int r = static_cast<int>((c + kRound) - kRound);
    return static_cast<unsigned char>(std::min(std::max(r, 0), 255));
  }
  const int d_, x0_, x1_, bx0_, W_;
  const double v0_, fy_;
  const float inv_weight_, Vg_, G_;
  const bool noisy_;
  const float noise_scale_;
  const cv::Mat& bank_;
  Scratch& scratch_;
  unsigned char* const out_;
  int ox_ = 0, oy_ = 0;
};
}  // namespace

struct SceneRenderer::Impl {
  /// Scratch buffers of this renderer, grown and never shrunk (one camera's renders allocate and
  /// fault in nothing after the first): one set per render running at once (two regions of one
  /// camera drawn on both cores), taken from and given back to the free list under the mutex.
  std::mutex scratch_mutex;
  std::vector<std::unique_ptr<Scratch>> free_scratch;
  std::size_t made = 0;  ///< scratch sets made (the most renders that have run at once)
  /// A scratch set for one render, back on the free list when the render returns (or throws).
  class Lease {
   public:
    explicit Lease(Impl& m) : m_(m) {
      const std::lock_guard<std::mutex> lock(m_.scratch_mutex);
      if (m_.free_scratch.empty()) {
        s_ = std::make_unique<Scratch>();
        // Room on the free list for every set made, so that giving one back cannot allocate (or throw).
        m_.free_scratch.reserve(++m_.made);
      } else {
        s_ = std::move(m_.free_scratch.back());
        m_.free_scratch.pop_back();
      }
    }
    ~Lease() {
      const std::lock_guard<std::mutex> lock(m_.scratch_mutex);
      m_.free_scratch.push_back(std::move(s_));
    }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Scratch& get() { return *s_; }

   private:
    Impl& m_;
    std::unique_ptr<Scratch> s_;
  };
  std::vector<PlacedTag> tags;  // target first
  // The mosaic and its mirror images, 2W x 2H (plus one wrapped row and column for the bilinear
  // footprint): one period of the mirror tiling, so a lookup only wraps. Empty: uniform gray.
  cv::Mat tiled;
  int W = 0, H = 0;             // the mosaic's size
  double texel = 5e-4;
  Eigen::Vector2d mosaic_offset = Eigen::Vector2d::Zero();
  double gray = 128;
  double gx = 0, gy = 0;        // gradient_per_m * direction
  double vignetting = 0, amp = 0, period = 4;

};

SceneRenderer::SceneRenderer(const CameraModel& camera, int target_id, double target_size_m, const SceneOptions& o)
    : impl_(std::make_unique<Impl>()), camera_(camera) {
  if (camera.width() <= 0 || camera.height() <= 0) throw InputError("SceneRenderer: the camera needs an image size");
  if (target_id < 0 || target_id > 586) throw InputError("SceneRenderer: target id " + std::to_string(target_id) + " is not in tag36h11 (0..586)");
  if (!(target_size_m > 0) || !std::isfinite(target_size_m)) throw InputError("SceneRenderer: the target size must be a length > 0 (m)");
  checkSceneOptions(o);
  apriltag_family_t* family = tag36h11_create();
  impl_->tags.push_back(makeTag(family, target_id, target_size_m, Eigen::Vector2d::Zero(), 0.0));
  for (const SceneTag& t : o.distractors) impl_->tags.push_back(makeTag(family, t.id, t.size_m, t.centre_m, t.yaw_rad));
  tag36h11_destroy(family);
  if (!o.photos.empty()) {
    const int pw = static_cast<int>(o.photos[0].getWidth()), ph = static_cast<int>(o.photos[0].getHeight());
    const int n = static_cast<int>(o.photos.size()), cols = std::min(o.mosaic_cols, n), rows = (n + cols - 1) / cols;
    cv::Mat mosaic(rows * ph, cols * pw, CV_8U, cv::Scalar(o.background_gray));
    for (int k = 0; k < n; ++k) {
      const cv::Mat photo(ph, pw, CV_8U, const_cast<unsigned char*>(o.photos[static_cast<std::size_t>(k)].bitmap));
      photo.copyTo(mosaic(cv::Rect((k % cols) * pw, (k / cols) * ph, pw, ph)));
    }
    const int W = mosaic.cols, H = mosaic.rows;
    impl_->W = W;
    impl_->H = H;
    impl_->tiled = cv::Mat(2 * H + 1, 2 * W + 1, CV_8U);
    cv::Mat flipped;
    mosaic.copyTo(impl_->tiled(cv::Rect(0, 0, W, H)));
    cv::flip(mosaic, flipped, 1);
    flipped.copyTo(impl_->tiled(cv::Rect(W, 0, W, H)));
    cv::flip(mosaic, flipped, 0);
    flipped.copyTo(impl_->tiled(cv::Rect(0, H, W, H)));
    cv::flip(mosaic, flipped, -1);
    flipped.copyTo(impl_->tiled(cv::Rect(W, H, W, H)));
    impl_->tiled(cv::Rect(0, 0, 1, 2 * H)).copyTo(impl_->tiled(cv::Rect(2 * W, 0, 1, 2 * H)));
    impl_->tiled(cv::Rect(0, 0, 2 * W + 1, 1)).copyTo(impl_->tiled(cv::Rect(0, 2 * H, 2 * W + 1, 1)));
  }
  impl_->texel = o.texel_m;
  impl_->mosaic_offset = o.mosaic_offset_m;
  impl_->gray = o.background_gray;
  impl_->gx = o.gradient_per_m * std::cos(o.gradient_direction_rad);
  impl_->gy = o.gradient_per_m * std::sin(o.gradient_direction_rad);
  impl_->vignetting = o.vignetting;
  impl_->amp = o.exposure_amplitude;
  impl_->period = o.exposure_period_s;
  noiseBank();  // built here, once per process, rather than in a frame
}

SceneRenderer::~SceneRenderer() = default;

std::vector<std::vector<Eigen::Vector3d>> SceneRenderer::tagCorners() const {
  std::vector<std::vector<Eigen::Vector3d>> out;
  for (const PlacedTag& t : impl_->tags) {
    const double s = 0.5 * t.size;
    std::vector<Eigen::Vector3d> c;
    for (const Eigen::Vector2d& l : {Eigen::Vector2d(-s, -s), Eigen::Vector2d(s, -s), Eigen::Vector2d(s, s), Eigen::Vector2d(-s, s)}) {
      c.emplace_back(t.centre.x() + t.c * l.x() - t.s * l.y(), t.centre.y() + t.s * l.x() + t.c * l.y(), 0.0);
    }
    out.push_back(c);
  }
  return out;
}

vpImage<unsigned char> SceneRenderer::render(const SceneFrame& frame, int downscale) const {
  vpImage<unsigned char> I;
  render(frame, downscale, 0, 0, camera_.width(), camera_.height(), I);
  return I;
}

void SceneRenderer::render(const SceneFrame& f, int d, int x0, int y0, int x1, int y1, vpImage<unsigned char>& image) const {
  draw(f, d, x0, y0, x1, y1, nullptr, image);
}

void SceneRenderer::renderPixels(const SceneFrame& f, const PixelMask& mask, vpImage<unsigned char>& image) const {
  if (f.blur_sigma_px > 0) throw InputError("SceneRenderer: a pixel set cannot be drawn with optical blur (each pixel needs its neighbours); draw a rectangle");
  if (f.supersample != 1) throw InputError("SceneRenderer: a pixel set is drawn with supersample 1, got " + std::to_string(f.supersample) + "; draw a rectangle");
  if (mask.width < 0 || mask.height < 0 || mask.on.size() != static_cast<std::size_t>(mask.width) * static_cast<std::size_t>(mask.height)) {
    throw InputError("SceneRenderer: the pixel mask's bytes (" + std::to_string(mask.on.size()) + ") do not match its " + std::to_string(mask.width) + " x " +
                     std::to_string(mask.height) + " rectangle");
  }
  draw(f, 1, mask.x0, mask.y0, mask.x0 + mask.width, mask.y0 + mask.height, &mask, image);
}

namespace {

void checkFrame(const SceneFrame& f, int d) {
  if (d < 1 || d > 8) throw InputError("SceneRenderer: downscale must be 1..8, got " + std::to_string(d));
  if (f.supersample < 1 || f.supersample > 4) throw InputError("SceneRenderer: supersample must be 1..4, got " + std::to_string(f.supersample));
  if (f.cMo.empty() || f.cMo.size() > 64) throw InputError("SceneRenderer: a frame needs 1..64 pose samples, got " + std::to_string(f.cMo.size()));
  if (!(f.noise_sigma >= 0) || !std::isfinite(f.noise_sigma)) throw InputError("SceneRenderer: noise_sigma must be >= 0 gray levels");
  if (!(f.blur_sigma_px >= 0) || !std::isfinite(f.blur_sigma_px)) throw InputError("SceneRenderer: blur_sigma_px must be >= 0 px");
  if (!(f.exposure > 0) || !std::isfinite(f.exposure)) throw InputError("SceneRenderer: exposure must be > 0");
}

/// One row of samples' buffers (Scratch's, sized to the widest row), each in L1 while the row is
/// drawn: the plane points, whether the ray meets the plane, the texel, the radiance before the
/// light, whether a tag covers the sample.
struct RowBuffers {
  float *px, *py, *tj, *ti, *val;
  unsigned char *hit, *on, *covered;
};

RowBuffers rowBuffers(Scratch& scratch, int gw) {
  for (std::vector<float>* v : {&scratch.px, &scratch.py, &scratch.tj, &scratch.ti, &scratch.val}) v->resize(static_cast<std::size_t>(gw));
  scratch.hit.resize(static_cast<std::size_t>(gw));
  scratch.on.resize(static_cast<std::size_t>(gw));
  scratch.covered.resize(static_cast<std::size_t>(gw));
  return {scratch.px.data(), scratch.py.data(), scratch.tj.data(), scratch.ti.data(), scratch.val.data(),
          scratch.hit.data(), scratch.on.data(), scratch.covered.data()};
}

/// The background: the tiled mosaic (its texel map from plane points and its period) or a gray field.
struct Mosaic {
  const unsigned char* texels = nullptr;  // nullptr: untextured
  std::ptrdiff_t stride = 0;
  float pw = 0, ph = 0, ipw = 0, iph = 0;  // the period (2 W x 2 H texels) and its inverse
  float t00 = 0, t02 = 0, t11 = 0, t12 = 0;  // plane (x, y) -> texel (j, i)
  float gray = 0;
};

/// The samples of one row: contiguous (a rectangle; col null) or gathered (a mask; col their columns U).
struct RowSamples {
  const int* col;
  int cnt;
  /// The samples of columns [Ua, Ub): indices [ia, ib) of the row.
  void span(int Ua, int Ub, int& ia, int& ib) const {
    if (!col) {
      ia = Ua;
      ib = Ub;
      return;
    }
    ia = static_cast<int>(std::lower_bound(col, col + cnt, Ua) - col);
    ib = static_cast<int>(std::lower_bound(col, col + cnt, Ub) - col);
  }
};

/// The plane point of each sample without a lens model, and whether its ray meets the plane at all
/// (if not: the point 0, which only the light reads, as gain 1) (vectorised). xr, kx2: the samples'
/// rays; yr, ky2: the row's; a: Hinv's second column times yr.
void planeRow(const float* __restrict xrr, const float* __restrict kx2r, float ky2, const Eigen::Matrix3f& Hinv, const Eigen::Vector3f& a, int cnt,
              RowBuffers& b) {
  const float h00 = Hinv(0, 0), h02 = Hinv(0, 2), h10 = Hinv(1, 0), h12 = Hinv(1, 2), h20 = Hinv(2, 0), h22 = Hinv(2, 2);
  for (int U = 0; U < cnt; ++U) {
    const float z = 1.0f - kx2r[U] - ky2, x = xrr[U];
    const float wx = h00 * x + a[0] + h02 * z, wy = h10 * x + a[1] + h12 * z, wz = h20 * x + a[2] + h22 * z;
    const bool hit = z > 0 && wz > 0;
    const float iz = 1.0f / (hit ? wz : 1.0f);
    b.px[U] = hit ? wx * iz : 0.0f;
    b.py[U] = hit ? wy * iz : 0.0f;
    b.hit[U] = hit ? 1 : 0;
  }
}

/// The tags on row V: the first tag covering a sample is what it sees (its value into val, covered set).
void tagsRow(const std::vector<PlacedTag>& tags, const std::vector<Eigen::AlignedBox2i>& boxes, int V, const RowSamples& row, RowBuffers& b) {
  std::fill(b.covered, b.covered + row.cnt, static_cast<unsigned char>(0));
  for (std::size_t t = 0; t < tags.size(); ++t) {
    const Eigen::AlignedBox2i& bx = boxes[t];
    if (V < bx.min().y() || V >= bx.max().y()) continue;
    const PlacedTag& tag = tags[t];
    const TagFrame placed{static_cast<float>(tag.c),         static_cast<float>(tag.s), static_cast<float>(tag.centre.x()),
                          static_cast<float>(tag.centre.y()), static_cast<float>(tag.h), static_cast<float>(tag.inv_pitch),
                          static_cast<float>(tag.half),       static_cast<float>(tag.tw - 1)};
    int U0 = 0, U1 = 0;
    row.span(bx.min().x(), bx.max().x(), U0, U1);
    // The tag's texel at each sample of the row's span (vectorised), then a bilinear lookup where
    // the sample falls on the tag.
    tagTexels(b.px, b.py, b.hit, b.covered, b.tj, b.ti, b.on, U0, U1, placed);
    const int tw = tag.tw;
    const float* tex = tag.ftexture.data();
    for (int U = U0; U < U1; ++U) {
      if (!b.on[U]) continue;
      const float j = b.tj[U], i = b.ti[U];
      const int j0 = std::min(static_cast<int>(j), tw - 2), i0 = std::min(static_cast<int>(i), tw - 2);
      const float fa = j - static_cast<float>(j0), fb = i - static_cast<float>(i0);
      const float* p = tex + static_cast<std::ptrdiff_t>(i0) * tw + j0;
      const float top = p[0] + fa * (p[1] - p[0]), bottom = p[tw] + fa * (p[tw + 1] - p[tw]);
      b.val[U] = top + fb * (bottom - top);
      b.covered[U] = 1;
    }
  }
}

/// The samples' mosaic texels wrapped into one period. The shift that wraps a texel is a whole
/// number of periods and the mosaic is periodic, so a sample's value does not depend on which
/// shift its row takes. A row whose texels fit in one period (nearly all) is wrapped by one shift;
/// others sample by sample.
void wrapTexels(const Mosaic& m, int cnt, RowBuffers& b) {
  const auto [jmin, jmax, imin, imax] = mosaicTexels(b.px, b.py, b.hit, b.tj, b.ti, cnt, m.t00, m.t02, m.t11, m.t12);
  const bool any_hit = jmin <= jmax;  // else every sample is the far wall (gray): any shift will do
  const float sj = any_hit ? m.pw * std::floor(jmin * m.ipw) : 0.0f, si = any_hit ? m.ph * std::floor(imin * m.iph) : 0.0f;
  if (jmax - sj < m.pw - 1e-3f && imax - si < m.ph - 1e-3f) {
    for (int U = 0; U < cnt; ++U) {
      b.tj[U] = std::min(std::max(b.tj[U] - sj, 0.0f), m.pw - 1e-3f);
      b.ti[U] = std::min(std::max(b.ti[U] - si, 0.0f), m.ph - 1e-3f);
    }
    return;
  }
  for (int U = 0; U < cnt; ++U) {
    const float j = b.tj[U], i = b.ti[U];
    // floor by truncation (|j| <= 1e6 fits an int; std::floor is a call without SSE4.1)
    const float fj = static_cast<float>(static_cast<int>(j * m.ipw)), fi = static_cast<float>(static_cast<int>(i * m.iph));
    float mj = j - m.pw * (fj > j * m.ipw ? fj - 1.0f : fj), mi = i - m.ph * (fi > i * m.iph ? fi - 1.0f : fi);
    // Rounding can leave the wrapped value a hair outside [0, period): fold it back, or the
    // bilinear footprint would leave the tiled mosaic.
    mj = mj < 0 ? mj + m.pw : mj >= m.pw ? mj - m.pw : mj;
    mi = mi < 0 ? mi + m.ph : mi >= m.ph ? mi - m.ph : mi;
    b.tj[U] = std::min(std::max(mj, 0.0f), m.pw - 1e-3f);
    b.ti[U] = std::min(std::max(mi, 0.0f), m.ph - 1e-3f);
  }
}

/// The background where no tag is: a bilinear lookup in the tiled mosaic, or the gray field.
void backgroundRow(const Mosaic& m, int cnt, RowBuffers& b) {
  if (!m.texels) {
    for (int U = 0; U < cnt; ++U) b.val[U] = b.covered[U] ? b.val[U] : m.gray;
    return;
  }
  wrapTexels(m, cnt, b);
  const std::ptrdiff_t ms = m.stride;
  for (int U = 0; U < cnt; ++U) {
    if (b.covered[U]) continue;
    if (!b.hit[U]) {
      b.val[U] = m.gray;
      continue;
    }
    const float j = b.tj[U], i = b.ti[U];
    const int j0 = static_cast<int>(j), i0 = static_cast<int>(i);
    const float fa = j - static_cast<float>(j0), fb = i - static_cast<float>(i0);
    const unsigned char* p = m.texels + static_cast<std::ptrdiff_t>(i0) * ms + j0;
    const float top = static_cast<float>(p[0]) + fa * (static_cast<float>(p[1]) - static_cast<float>(p[0]));
    const float bottom = static_cast<float>(p[ms]) + fa * (static_cast<float>(p[ms + 1]) - static_cast<float>(p[ms]));
    b.val[U] = top + fb * (bottom - top);
  }
}

/// The mosaic `tiled` (W x H photo texels of `texel` m, centred at `offset` on the plane, tiled
/// mirrored into 2W x 2H), or a gray field when it is empty.
Mosaic mosaicOf(const cv::Mat& tiled, int W, int H, double texel, const Eigen::Vector2d& offset, double gray) {
  Mosaic out;
  out.gray = static_cast<float>(gray);
  if (tiled.empty()) return out;
  // Plane (x, y, 1) -> the tiled mosaic's texel (j, i, 1), unwrapped.
  out.texels = tiled.ptr<unsigned char>(0);
  out.stride = static_cast<std::ptrdiff_t>(tiled.step[0]);
  out.pw = 2.0f * static_cast<float>(W);
  out.ph = 2.0f * static_cast<float>(H);
  out.ipw = 1.0f / out.pw;
  out.iph = 1.0f / out.ph;
  out.t00 = static_cast<float>(1 / texel);
  out.t02 = static_cast<float>(-offset.x() / texel + 0.5 * W - 0.5);
  out.t11 = static_cast<float>(-1 / texel);
  out.t12 = static_cast<float>(offset.y() / texel + 0.5 * H - 0.5);
  return out;
}

/// Each sample column's ray, undistorted (eq 4-5: x_u = x_d / (1 - k rho^2)) and scaled by
/// 1 - k rho^2 so that it needs no division: (x_d / fx, y_d / fy, 1 - k rho^2) points the same way
/// (xr: x_d / fx; kx2: k mu^2 X^2, the row adds k Y^2). Outside the distortion model's domain
/// (1 - k rho^2 <= 0) the sample sees the far wall.
void sampleRays(const CameraModel& cam, int bx0, int d, double step, int gw, std::vector<float>& xr, std::vector<float>& kx2) {
  const double fx = cam.fx(), u0 = cam.u0(), k = cam.k(), mu2 = cam.mu() * cam.mu();
  xr.resize(static_cast<std::size_t>(gw));
  kx2.resize(xr.size());
  for (int U = 0; U < gw; ++U) {
    const double X = bx0 * d + (U + 0.5) * step - 0.5 - u0;
    xr[static_cast<std::size_t>(U)] = static_cast<float>(X / fx);
    kx2[static_cast<std::size_t>(U)] = static_cast<float>(k * mu2 * X * X);
  }
}

/// Where a rectangle is drawn: the output rectangle [x0, x1) x [y0, y1) (binned px), the block
/// drawn around it (bx0, by0, bw x bh: with the blur's margin) and its grid of samples (gw x gh).
struct Grid {
  int x0, y0, x1, y1, bx0, by0, bw, bh, gw, gh;
};

/// The sensor's gains and noise on the accumulated radiance, into the image: a mask's pixels, or
/// the rectangle's (its s x s samples averaged, then the optical blur).
void develop(const SceneFrame& f, const CameraModel& cam, int d, const Grid& g, double vignetting, double gain_t, const PixelMask* mask,
             Scratch& scratch, vpImage<unsigned char>& image) {
  const int n = static_cast<int>(f.cMo.size());
  const double total_weight = n == 1 ? 1.0 : 2.0 * (n - 1);
  float* const accb = scratch.acc.data();
  // The sensor, one output row at a time.
  Sensor sensor(cam, d, g.x0, g.x1, g.bx0, g.gw, static_cast<float>(1.0 / total_weight), static_cast<float>(vignetting), static_cast<float>(gain_t),
                f.noise_sigma, f.seed, scratch, image);
  if (mask) {
    for (const Scratch::Row& row : scratch.rows) sensor.maskRow(g.by0 + row.V, accb + row.offset, scratch.cols.data() + row.offset, row.count);
    return;
  }
  cv::Mat acc(g.gh, g.gw, CV_32F, accb);
  cv::Mat radiance = acc;
  if (f.supersample > 1) {
    radiance = view(scratch.radiance, g.bh, g.bw, CV_32F);
    cv::resize(acc, radiance, cv::Size(g.bw, g.bh), 0, 0, cv::INTER_AREA);
  }
  const double blur = f.blur_sigma_px / d;
  if (blur > 0) cv::GaussianBlur(radiance, radiance, cv::Size(0, 0), blur);
  for (int v = g.y0; v < g.y1; ++v) sensor.row(v, radiance.ptr<float>(v - g.by0) + (g.x0 - g.bx0), g.x1 - g.x0, nullptr, g.x0);
}

/// The light (gain 1 + lx x + ly y, clamped) times the radiance, with the time weight wq, into the
/// accumulator: set by the first pose sample, added by the others (vectorised).
void lightRow(float* __restrict ar, const RowBuffers& b, int cnt, float lx, float ly, float wq, bool first) {
  if (first) {
    for (int U = 0; U < cnt; ++U) ar[U] = wq * std::min(std::max(1.0f + lx * b.px[U] + ly * b.py[U], 0.1f), 3.0f) * b.val[U];
  } else {
    for (int U = 0; U < cnt; ++U) ar[U] += wq * std::min(std::max(1.0f + lx * b.px[U] + ly * b.py[U], 0.1f), 3.0f) * b.val[U];
  }
}

}  // namespace

void SceneRenderer::draw(const SceneFrame& f, int d, int x0, int y0, int x1, int y1, const PixelMask* mask, vpImage<unsigned char>& image) const {
  checkFrame(f, d);
  const CameraModel& cam = camera_;
  const int W = (cam.width() + d - 1) / d, H = (cam.height() + d - 1) / d;
  if (image.getWidth() != static_cast<unsigned>(W) || image.getHeight() != static_cast<unsigned>(H)) image.resize(static_cast<unsigned>(H), static_cast<unsigned>(W), 0);
  // The rectangle clamped to the image. A mask's bytes stay indexed from its own origin
  // (gatherMaskRows); its pixels outside the image are skipped row by row below.
  x0 = std::clamp(x0, 0, W), x1 = std::clamp(x1, 0, W), y0 = std::clamp(y0, 0, H), y1 = std::clamp(y1, 0, H);
  if (x1 <= x0 || y1 <= y0) return;
  const Impl& m = *impl_;
  const int s = f.supersample, n = static_cast<int>(f.cMo.size());
  // The optical blur acts on the scene's radiance before the sensor's gains: with blur, the
  // rectangle is drawn with a margin the kernel reaches into (OpenCV's float kernel: 4 sigma).
  const double blur = f.blur_sigma_px / d;
  const int margin = blur > 0 ? static_cast<int>(std::ceil(4 * blur)) + 1 : 0;
  const int bx0 = x0 - margin, by0 = y0 - margin, bw = x1 - x0 + 2 * margin, bh = y1 - y0 + 2 * margin;
  // The samples: a grid of s x s per output pixel, d / s full-resolution pixels apart.
  const Grid g{x0, y0, x1, y1, bx0, by0, bw, bh, bw * s, bh * s};
  const int gw = g.gw, gh = g.gh;
  const double step = static_cast<double>(d) / s;
  const double fy = cam.fy(), v0 = cam.v0(), k = cam.k();
  Impl::Lease lease(*impl_);
  Scratch& scratch = lease.get();
  std::vector<float> xr, kx2;
  sampleRays(cam, bx0, d, step, gw, xr, kx2);
  // The rows of samples drawn. A rectangle: every row, every sample. A mask: its rows with a pixel
  // in the set, each with the columns (U) of its pixels, their rays gathered.
  using Row = Scratch::Row;  // offset: into the accumulator (and, for a mask, the gathered columns)
  std::vector<Row>& rows = scratch.rows;
  rows.clear();
  std::size_t total = 0;
  if (mask) {
    total = gatherMaskRows(*mask, bx0, by0, gw, gh, xr, kx2, scratch);
  } else {
    for (int V = 0; V < gh; ++V) rows.push_back(Row{V, gw, static_cast<std::size_t>(V) * static_cast<std::size_t>(gw)});
    total = static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh);
  }
  if (scratch.acc.size() < total) scratch.acc.resize(total);
  float* const accb = scratch.acc.data();
  const bool lens = cam.hasLens();
  if (lens) lensRays(cam, bx0, by0, d, step, mask != nullptr, scratch);
  RowBuffers b = rowBuffers(scratch, gw);
  const Mosaic background = mosaicOf(m.tiled, m.W, m.H, m.texel, m.mosaic_offset, m.gray);
  const float lx = static_cast<float>(m.gx), ly = static_cast<float>(m.gy);
  for (int q = 0; q < n; ++q) {
    const Pose& cMo = f.cMo[static_cast<std::size_t>(q)];
    const Eigen::Matrix3d R = cMo.rotation();
    Eigen::Matrix3d Hm;
    Hm << R.col(0), R.col(1), cMo.t;
    const Eigen::Matrix3f Hinv = Hm.inverse().cast<float>();  // camera ray -> plane point
    const float wq = static_cast<float>(n == 1 || q == 0 || q == n - 1 ? 1.0 : 2.0);
    tagGridBoxes(m.tags, cam, cMo, step, bx0 * s, by0 * s, gw, gh, scratch.boxes);
    for (const Row& row : rows) {
      const RowSamples samples{mask ? scratch.cols.data() + row.offset : nullptr, row.count};
      if (lens) {
        planePoints(scratch.lx.data() + row.offset, scratch.ly.data() + row.offset, scratch.lz.data() + row.offset, Hinv, row.count, b.px, b.py, b.hit);
      } else {
        const double Y = by0 * d + (row.V + 0.5) * step - 0.5 - v0;
        const float yr = static_cast<float>(Y / fy);
        const Eigen::Vector3f a(Hinv(0, 1) * yr, Hinv(1, 1) * yr, Hinv(2, 1) * yr);
        planeRow(mask ? scratch.gxr.data() + row.offset : xr.data(), mask ? scratch.gkx2.data() + row.offset : kx2.data(), static_cast<float>(k * Y * Y),
                 Hinv, a, row.count, b);
      }
      tagsRow(m.tags, scratch.boxes, row.V, samples, b);  // the tags first: the background only where none covers a sample
      backgroundRow(background, row.count, b);
      lightRow(accb + row.offset, b, row.count, lx, ly, wq, q == 0);
    }
  }
  const double gain_t = f.exposure * (1.0 + m.amp * std::sin(2.0 * M_PI * f.time_s / m.period));
  develop(f, cam, d, g, m.vignetting, gain_t, mask, scratch, image);
}

}  // namespace asv
