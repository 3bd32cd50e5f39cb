// SPDX-License-Identifier: GPL-2.0-or-later
#include "vision/pixel_mask.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "geometry/error.h"

namespace asv {

void PixelMask::reset(int x0_px, int y0_px, int width_px, int height_px) {
  if (width_px < 0 || height_px < 0) throw InputError("PixelMask: the rectangle's size must be >= 0, got " + std::to_string(width_px) + " x " + std::to_string(height_px));
  x0 = x0_px;
  y0 = y0_px;
  width = width_px;
  height = height_px;
  on.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0);
}

void PixelMask::addRect(int xa, int ya, int xb, int yb) {
  xa = std::max(xa, x0), ya = std::max(ya, y0), xb = std::min(xb, x0 + width), yb = std::min(yb, y0 + height);
  for (int y = ya; y < yb; ++y)
    if (xb > xa) std::fill_n(on.data() + static_cast<std::ptrdiff_t>(y - y0) * width + (xa - x0), xb - xa, static_cast<unsigned char>(1));
}

void PixelMask::addConvex(const std::vector<Eigen::Vector2d>& p) {
  if (p.size() < 3) return;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double ymin = kInf, ymax = -kInf;
  for (const Eigen::Vector2d& v : p) {
    if (!v.allFinite()) throw InputError("PixelMask: a polygon vertex is not finite");
    ymin = std::min(ymin, v.y());
    ymax = std::max(ymax, v.y());
  }
  // ViSP's convention: pixel (x, y) has its centre at (x, y).
  const int ya = std::max(y0, static_cast<int>(std::max(std::ceil(ymin), -1e9))), yb = std::min(y0 + height - 1, static_cast<int>(std::min(std::floor(ymax), 1e9)));
  for (int y = ya; y <= yb; ++y) {
    // The polygon's chord along the row's centre line.
    const double yc = y;
    double xl = kInf, xr = -kInf;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Eigen::Vector2d& a = p[i];
      const Eigen::Vector2d& b = p[(i + 1) % p.size()];
      if ((a.y() <= yc && b.y() >= yc) || (b.y() <= yc && a.y() >= yc)) {
        const double x = a.y() == b.y() ? std::min(a.x(), b.x()) : a.x() + (yc - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
        const double x2 = a.y() == b.y() ? std::max(a.x(), b.x()) : x;
        xl = std::min(xl, x);
        xr = std::max(xr, x2);
      }
    }
    if (!(xl <= xr)) continue;
    addRect(static_cast<int>(std::clamp(std::ceil(xl), -1e9, 1e9)), y, static_cast<int>(std::clamp(std::floor(xr), -1e9, 1e9)) + 1, y + 1);
  }
}

void PixelMask::addGrid(int gx, int gy, int step) {
  if (step < 1) throw InputError("PixelMask: the grid step must be >= 1, got " + std::to_string(step));
  // The first coordinate >= lo on the grid (congruent to origin modulo step).
  const auto first = [step](int origin, int lo) { return lo + ((origin - lo) % step + step) % step; };
  for (int y = first(gy, y0); y < y0 + height; y += step) {
    unsigned char* r = on.data() + static_cast<std::ptrdiff_t>(y - y0) * width;
    for (int x = first(gx, x0); x < x0 + width; x += step) r[x - x0] = 1;
  }
}

std::size_t PixelMask::count() const { return static_cast<std::size_t>(std::count_if(on.begin(), on.end(), [](unsigned char b) { return b != 0; })); }

}  // namespace asv
