// SPDX-License-Identifier: GPL-2.0-or-later
// The sources that read files: image folders, videos through OpenCV, raw concatenated MJPEG.
#include <glob.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <visp3/core/vpImageConvert.h>
#include <visp3/io/vpImageIo.h>

#include "capture/source_spec.h"
#include "geometry/error.h"
#include "io/indexed_files.h"

namespace asv::capture {
namespace {

constexpr double kDefaultFps = 30.0;

vpImage<unsigned char> grayOf(const cv::Mat& m) {
  cv::Mat gray;
  if (m.channels() == 1) {
    gray = m;
  } else {
    cv::cvtColor(m, gray, m.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  }
  vpImage<unsigned char> I;
  vpImageConvert::convert(gray, I);
  return I;
}

/// The files of a printf pattern by index, or of a glob numbered in name order from 0.
std::map<int, std::string> imageFiles(const SourceSpec& spec) {
  if (spec.target.find_first_of("*?[") == std::string::npos) return io::expandIndexedPattern(spec.target);
  glob_t g{};
  const int rc = ::glob(spec.target.c_str(), 0, nullptr, &g);
  std::map<int, std::string> files;
  if (rc == 0) {
    for (std::size_t i = 0; i < g.gl_pathc; ++i) files[static_cast<int>(i)] = g.gl_pathv[i];  // glob sorts
  }
  globfree(&g);
  return files;
}

class ImagesSource : public FrameSource {
 public:
  ImagesSource(const SourceSpec& spec, std::map<int, std::string> files, double fps)
      : FrameSource(spec.text), files_(std::move(files)), fps_(fps), it_(files_.begin()), first_(files_.begin()->first), expected_(first_) {}
  FrameClock clock() const override { return FrameClock::Rate; }
  std::optional<CapturedFrame> next() override {
    while (it_ != files_.end()) {
      const auto [index, file] = *it_++;
      for (; expected_ < index; ++expected_) skip(expected_, "no file for this index");
      expected_ = index + 1;
      vpImage<unsigned char> I;
      try {
        vpImageIo::read(I, file);
      } catch (const std::exception& e) {
        skip(index, file + ": cannot read image: " + e.what());
        continue;
      }
      if (I.getSize() == 0) {
        skip(index, file + ": empty image");
        continue;
      }
      if (framesRead() > 0 && (I.getWidth() != width_ || I.getHeight() != height_)) {
        skip(index, file + ": " + std::to_string(I.getWidth()) + "x" + std::to_string(I.getHeight()) + " where the first image was " +
                        std::to_string(width_) + "x" + std::to_string(height_));
        continue;
      }
      width_ = I.getWidth();
      height_ = I.getHeight();
      return deliver(index, (index - first_) / fps_, std::move(I));
    }
    return std::nullopt;
  }

 private:
  std::map<int, std::string> files_;
  double fps_;
  std::map<int, std::string>::const_iterator it_;
  int first_, expected_;
  unsigned width_ = 0, height_ = 0;
};

/// A video OpenCV opens; times from the container (CAP_PROP_POS_MSEC), frame numbers from its
/// position, so that a frame the decoder could not return shows as a gap.
class VideoSource : public FrameSource {
 public:
  explicit VideoSource(const SourceSpec& spec) : FrameSource(spec.text) {
    try {
      cap_.open(spec.target, cv::CAP_FFMPEG);  // (the other backends, tried in turn, print as they fail)
    } catch (const cv::Exception& e) {
      throw InputError("frame source '" + spec.text + "': OpenCV cannot open it: " + e.what());
    }
    if (!cap_.isOpened()) {
      throw InputError("frame source '" + spec.text + "': OpenCV opens no video stream in '" + spec.target +
                       "' (a raw MJPEG stream wants the suffix .mjpeg; image folders are images:PATTERN)");
    }
    const double n = cap_.get(cv::CAP_PROP_FRAME_COUNT);
    declared_ = std::isfinite(n) && n > 0 && n < 1e9 ? static_cast<int>(n) : 0;
  }
  FrameClock clock() const override { return FrameClock::Container; }
  std::optional<CapturedFrame> next() override {
    cv::Mat m;
    // A frame that does not decode is tried past (a corrupt frame mid-file); the end is a run of
    // failures or the declared frame count.
    for (int failures = 0; failures < kMaxFailures; ++failures) {
      if (declared_ > 0 && next_index_ >= declared_) break;
      if (cap_.read(m) && !m.empty()) {
        const int index = std::max(next_index_, static_cast<int>(std::lround(cap_.get(cv::CAP_PROP_POS_FRAMES))) - 1);
        for (; next_index_ < index; ++next_index_) skip(next_index_, "the decoder returned no frame");
        next_index_ = index + 1;
        const double t_s = cap_.get(cv::CAP_PROP_POS_MSEC) * 1e-3;
        return deliver(index, std::isfinite(t_s) ? t_s : 0.0, grayOf(m));
      }
      if (declared_ == 0) break;
    }
    // A truncated file: the frames its header declares and no decoder returned.
    for (; next_index_ < declared_; ++next_index_) skip(next_index_, "not in the file (truncated?)");
    return std::nullopt;
  }

 private:
  static constexpr int kMaxFailures = 32;
  cv::VideoCapture cap_;
  int declared_ = 0, next_index_ = 0;
};

/// JPEG images one after the other (what many MJPEG cameras and `ffmpeg -f mjpeg` write): each
/// frame from its start marker (FF D8) to its end marker (FF D9); a frame that does not decode, or
/// is cut off by the end of the file, is skipped.
class MjpegSource : public FrameSource {
 public:
  MjpegSource(const SourceSpec& spec, std::vector<unsigned char> bytes, double fps) : FrameSource(spec.text), bytes_(std::move(bytes)), fps_(fps) {}
  FrameClock clock() const override { return FrameClock::Rate; }
  std::optional<CapturedFrame> next() override {
    static const unsigned char soi[] = {0xFF, 0xD8, 0xFF}, eoi[] = {0xFF, 0xD9};
    while (pos_ < bytes_.size()) {
      const auto start = static_cast<std::size_t>(
          std::search(bytes_.begin() + static_cast<std::ptrdiff_t>(pos_), bytes_.end(), std::begin(soi), std::end(soi)) - bytes_.begin());
      if (start + sizeof soi > bytes_.size()) break;
      const auto begin = bytes_.begin() + static_cast<std::ptrdiff_t>(start);
      // The next frame's start bounds this one: a frame whose end marker is missing ends there.
      const auto following = std::search(begin + 2, bytes_.end(), std::begin(soi), std::end(soi));
      const auto end = std::find_end(begin + 2, following, std::begin(eoi), std::end(eoi));
      pos_ = static_cast<std::size_t>(following - bytes_.begin());
      const int index = index_++;
      if (end == following) {
        skip(index, "a JPEG frame without its end marker (cut off)");
        continue;
      }
      const cv::Mat data(1, static_cast<int>(end + 2 - begin), CV_8UC1, &*begin);
      cv::Mat m;
      try {
        m = cv::imdecode(data, cv::IMREAD_GRAYSCALE);
      } catch (const cv::Exception&) {
        m.release();
      }
      if (m.empty() || (framesRead() > 0 && (m.cols != cols_ || m.rows != rows_))) {
        skip(index, m.empty() ? "a JPEG frame that does not decode" : "a frame of another size than the first");
        continue;
      }
      cols_ = m.cols;
      rows_ = m.rows;
      return deliver(index, index / fps_, grayOf(m));
    }
    return std::nullopt;
  }

 private:
  std::vector<unsigned char> bytes_;
  double fps_;
  std::size_t pos_ = 0;
  int index_ = 0, cols_ = 0, rows_ = 0;
};

bool isRawMjpeg(const std::string& file) {
  std::string ext = std::filesystem::path(file).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".mjpeg" || ext == ".mjpg";
}

}  // namespace

std::unique_ptr<FrameSource> openImages(const SourceSpec& spec) {
  spec.allowOnly({"fps"});
  const double fps = spec.positive("fps", kDefaultFps);
  std::map<int, std::string> files = imageFiles(spec);
  if (files.empty()) throw InputError("frame source '" + spec.text + "': no file matches '" + spec.target + "'");
  return std::make_unique<ImagesSource>(spec, std::move(files), fps);
}

std::unique_ptr<FrameSource> openVideo(const SourceSpec& spec) {
  const std::string& file = spec.target;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw InputError("frame source '" + spec.text + "': no such file '" + file + "'");
  if (isRawMjpeg(file)) {
    spec.allowOnly({"fps"});
    std::ifstream in(file, std::ios::binary);
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return std::make_unique<MjpegSource>(spec, std::move(bytes), spec.positive("fps", kDefaultFps));
  }
  spec.allowOnly({});
  return std::make_unique<VideoSource>(spec);
}

}  // namespace asv::capture
