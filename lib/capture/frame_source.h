// SPDX-License-Identifier: GPL-2.0-or-later
// Where real frames come from: a folder of images, a video file, a V4L2 or FireWire (dc1394) camera.
// Each frame carries its capture time and the clock it was read from; a frame that cannot be read
// is skipped and counted with its index, and what was read before it stays good. docs/capture.md.
#pragma once

#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>
#include <visp3/core/vpImage.h>

namespace asv {

/// Where a source's frame times come from: the container's own timestamps (a video's), the
/// declared rate (`fps`, for image folders and raw MJPEG), or the camera driver's clock.
enum class FrameClock { Container, Rate, Driver };
/// "container", "fps", "driver".
std::string toString(FrameClock clock);

struct CapturedFrame {
  int index = 0;     ///< the frame's number in its source (image index, video frame, device count)
  double t_s = 0.0;  ///< capture time (s): from 0 at a file's first frame, the driver's time for a device
  vpImage<unsigned char> image;
};

struct SkippedFrame {
  int index = 0;
  std::string reason;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  FrameSource(const FrameSource&) = delete;
  FrameSource& operator=(const FrameSource&) = delete;
  /// The next frame that could be read, or nullopt once the source is exhausted. Frames that could
  /// not be read on the way are in skipped().
  virtual std::optional<CapturedFrame> next() = 0;
  virtual FrameClock clock() const = 0;
  /// The source as it was opened ("video:clip.avi").
  const std::string& name() const { return name_; }
  int framesRead() const { return read_; }
  const std::vector<SkippedFrame>& skipped() const { return skipped_; }

 protected:
  explicit FrameSource(std::string name) : name_(std::move(name)) {}
  /// Hands out a frame read (counts it).
  CapturedFrame deliver(int index, double t_s, vpImage<unsigned char>&& image);
  void skip(int index, const std::string& reason) { skipped_.push_back({index, reason}); }

 private:
  std::string name_;
  int read_ = 0;
  std::vector<SkippedFrame> skipped_;
};

/// Opens a source:
///   images:PATTERN[?fps=F]   a printf pattern with one integer field (img-%04d.png) or a glob
///                            (img-*.png, in name order); missing indices are skipped and counted;
///                            times index / F (default 30 fps);
///   video:FILE[?fps=F]       any container OpenCV reads (MP4, AVI, ...) with its timestamps; a raw
///                            concatenated MJPEG stream (.mjpeg, .mjpg) at F fps (default 30);
///   v4l2:/dev/videoN[?width=W&height=H&fps=F]   ViSP's vpV4l2Grabber (F: 25 or 50), the driver's times;
///   dc1394:GUID              ViSP's vp1394TwoGrabber (GUID in hex; 0 takes the first camera).
/// Throws asv::InputError naming the source and what was expected: an unknown kind or option, a
/// missing file, a device that is absent or cannot stream.
std::unique_ptr<FrameSource> openFrameSource(const std::string& spec);

/// Two sources paired by capture time: each frame of the first is paired with the second's frame
/// nearest in time when they are at most max_skew_s apart; frames that find no partner are counted.
class StereoFrameSource {
 public:
  StereoFrameSource(std::unique_ptr<FrameSource> first, std::unique_ptr<FrameSource> second, double max_skew_s);
  struct Pair {
    CapturedFrame first, second;
  };
  /// The next pair, or nullopt once either source is exhausted.
  std::optional<Pair> next();
  /// Frames of source 1 or 2 that were dropped without a partner.
  int unpaired(int source) const { return unpaired_[source == 1 ? 0 : 1]; }
  const FrameSource& source(int n) const { return n == 1 ? *first_ : *second_; }

 private:
  std::unique_ptr<FrameSource> first_, second_;
  double max_skew_s_;
  std::deque<CapturedFrame> a_, b_;  // frames read and not yet paired or dropped
  int unpaired_[2] = {0, 0};
};

}  // namespace asv
