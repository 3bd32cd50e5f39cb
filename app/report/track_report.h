// SPDX-License-Identifier: GPL-2.0-or-later
// asv track's output directory: frames.csv, the plots, and the frames annotated with the detected
// points (green), the points projected from the prediction made before the frame (red) and the
// search region (blue), as annotated.avi and a strip of eight frames (strip.png).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "capture/frame_source.h"
#include "servo/footage_tracker.h"

namespace asv::app::report {

class TrackReport {
 public:
  /// Creates DIR. The annotated video's rate is that of the first two frames' times (30 fps alone).
  explicit TrackReport(const std::string& dir);
  ~TrackReport();
  TrackReport(const TrackReport&) = delete;
  TrackReport& operator=(const TrackReport&) = delete;
  /// One frame, as tracked (camera 1's image).
  void add(const CapturedFrame& frame, const TrackedFrame& tracked);
  /// frames.csv, the plots, the video closed and the strip of eight frames evenly spaced.
  void finish(const std::vector<TrackedFrame>& frames);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace asv::app::report
