// SPDX-License-Identifier: GPL-2.0-or-later
// A set of image pixels (one byte each over a rectangle): what a sparse render draws
// (SceneRenderer::renderPixels) and what the detector reads (addAprilTagReads).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace asv {

/// A set of full-resolution pixels within the rectangle [x0, x0 + width) x [y0, y0 + height) of
/// the image: one byte per pixel, non-zero where the pixel belongs to the set.
struct PixelMask {
  int x0 = 0, y0 = 0, width = 0, height = 0;
  std::vector<unsigned char> on;
  /// An empty set over the rectangle (width, height >= 0).
  void reset(int x0_px, int y0_px, int width_px, int height_px);
  /// Adds the rectangle [xa, xb) x [ya, yb), clipped to the mask's.
  void addRect(int xa, int ya, int xb, int yb);
  /// Adds the pixels whose centre lies in the convex polygon `vertices` (image px, either winding),
  /// clipped to the mask's rectangle.
  void addConvex(const std::vector<Eigen::Vector2d>& vertices);
  /// Adds every `step`-th pixel of every `step`-th row counted from (gx, gy).
  void addGrid(int gx, int gy, int step);
  std::size_t count() const;
};

}  // namespace asv
