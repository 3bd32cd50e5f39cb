// SPDX-License-Identifier: GPL-2.0-or-later
// The target found frame after frame of one camera, searched first where it is about to be: the
// box of its pixels in the last frame, moved by the box's last displacement and widened by half its
// size (at least 24 px), and the whole image when it is not found there. A region a seventh of a
// 640x480 image detects AprilTags several times faster than the whole (asv_bench_track). Image
// space alone, so a camera node without the camera's model searches as asv track does.
#pragma once

#include <optional>
#include <vector>

#include "vision/target_finder.h"

namespace asv {

class StreamFinder {
 public:
  /// `use_region` false: every frame searched whole. Throws asv::InputError for a negative margin.
  explicit StreamFinder(const TargetSpec& spec, bool use_region = true, double margin = 0.5);
  /// The target's points in the next frame of the stream (nullopt: not found, region or whole).
  std::optional<TargetPoints> next(const vpImage<unsigned char>& image);
  /// AprilTag and AprilGrid targets: the tags of the next frame, those of the region when the
  /// target is among them, else the whole image's. Throws asv::InputError for a chessboard.
  std::vector<TagDetection> nextTags(const vpImage<unsigned char>& image);
  /// The last frame's region (nullopt: it was searched whole at once) and whether it held the target.
  const std::optional<PixelRegion>& region() const { return region_; }
  bool foundInRegion() const { return found_in_region_; }

 private:
  struct Box {
    double u0, v0, u1, v1;
  };
  std::optional<PixelRegion> predictRegion(int width, int height) const;
  void remember(const std::optional<TargetPoints>& points);
  /// The tags of the next frame (as nextTags) and, into `points`, the target's points among them.
  std::vector<TagDetection> searchTags(const vpImage<unsigned char>& image, std::optional<TargetPoints>& points);
  TargetSpec spec_;
  TargetFinder finder_;
  bool use_region_;
  double margin_;
  std::optional<Box> last_, before_;  // the target's pixel box in the last two frames (found in both)
  std::optional<PixelRegion> region_;
  bool found_in_region_ = false;
};

}  // namespace asv
