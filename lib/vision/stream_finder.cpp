// SPDX-License-Identifier: GPL-2.0-or-later
#include "vision/stream_finder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/error.h"

namespace asv {

StreamFinder::StreamFinder(const TargetSpec& spec, bool use_region, double margin)
    : spec_(spec), finder_(spec, false), use_region_(use_region), margin_(margin) {
  if (!(margin >= 0) || !std::isfinite(margin)) throw InputError("search region margin " + std::to_string(margin) + " (expected >= 0)");
}

std::optional<PixelRegion> StreamFinder::predictRegion(int width, int height) const {
  if (!use_region_ || !last_) return std::nullopt;
  // The box carried on by its last displacement, widened by half its size and by that displacement.
  double du = 0, dv = 0;
  if (before_) {
    du = 0.5 * (last_->u0 + last_->u1 - before_->u0 - before_->u1);
    dv = 0.5 * (last_->v0 + last_->v1 - before_->v0 - before_->v1);
  }
  const double size = std::max(last_->u1 - last_->u0, last_->v1 - last_->v0);
  const double m = std::max(24.0, margin_ * size) + std::hypot(du, dv);
  const auto at = [](double x, int hi) { return static_cast<int>(std::clamp(x, 0.0, static_cast<double>(hi))); };
  const PixelRegion r{at(std::floor(last_->u0 + du - m), width), at(std::floor(last_->v0 + dv - m), height),
                      at(std::ceil(last_->u1 + du + m), width), at(std::ceil(last_->v1 + dv + m), height)};
  // Most of the image: the whole at once. Next to none of it (the target leaving): the whole too.
  const double area = static_cast<double>(r.x1 - r.x0) * (r.y1 - r.y0);
  if (area > 0.6 * width * height || r.x1 - r.x0 < 16 || r.y1 - r.y0 < 16) return std::nullopt;
  return r;
}

void StreamFinder::remember(const std::optional<TargetPoints>& p) {
  if (!p || p->pixels.empty()) {
    last_.reset();
    before_.reset();
    return;
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Box b{kInf, kInf, -kInf, -kInf};
  for (const Eigen::Vector2d& px : p->pixels) {
    b.u0 = std::min(b.u0, px.x());
    b.u1 = std::max(b.u1, px.x());
    b.v0 = std::min(b.v0, px.y());
    b.v1 = std::max(b.v1, px.y());
  }
  before_ = last_;
  last_ = b;
}

std::optional<TargetPoints> StreamFinder::next(const vpImage<unsigned char>& image) {
  if (spec_.kind != TargetSpec::Kind::Chessboard) {
    std::optional<TargetPoints> p;
    searchTags(image, p);
    return p;
  }
  region_ = predictRegion(static_cast<int>(image.getWidth()), static_cast<int>(image.getHeight()));
  std::optional<TargetPoints> p;
  if (region_) p = finder_.points(image, *region_);
  found_in_region_ = p.has_value();
  if (!p) p = finder_.points(image);
  remember(p);
  return p;
}

std::vector<TagDetection> StreamFinder::nextTags(const vpImage<unsigned char>& image) {
  std::optional<TargetPoints> p;
  return searchTags(image, p);
}

std::vector<TagDetection> StreamFinder::searchTags(const vpImage<unsigned char>& image, std::optional<TargetPoints>& p) {
  region_ = predictRegion(static_cast<int>(image.getWidth()), static_cast<int>(image.getHeight()));
  std::vector<TagDetection> tags;
  p.reset();
  if (region_) {
    tags = finder_.tags(image, region_);
    p = targetPoints(spec_, tags);
  }
  found_in_region_ = p.has_value();
  if (!p) {
    tags = finder_.tags(image);
    p = targetPoints(spec_, tags);
  }
  remember(p);
  return tags;
}

}  // namespace asv
