// SPDX-License-Identifier: GPL-2.0-or-later
// Live cameras through ViSP's grabbers: V4L2 (vpV4l2Grabber) and IEEE 1394 (vp1394TwoGrabber),
// both in Debian's ViSP 3.5. Frame times are the driver's.
#include <sys/time.h>

#include <cstdlib>
#include <filesystem>
#include <visp3/core/vpConfig.h>
#include <visp3/core/vpException.h>

#include "capture/source_spec.h"
#include "geometry/error.h"

#ifdef VISP_HAVE_V4L2
#include <visp3/sensor/vpV4l2Grabber.h>
#endif
#ifdef VISP_HAVE_DC1394
#include <visp3/sensor/vp1394TwoGrabber.h>
#endif

namespace asv::capture {
namespace {

unsigned wholeOption(const SourceSpec& spec, const std::string& key) {
  const double v = spec.positive(key, 0.0);
  if (v != static_cast<double>(static_cast<unsigned>(v))) {
    throw InputError("frame source '" + spec.text + "': " + key + "=" + spec.options.at(key) + " (expected a whole number of pixels)");
  }
  return static_cast<unsigned>(v);
}

#ifdef VISP_HAVE_V4L2
class V4l2Source : public FrameSource {
 public:
  explicit V4l2Source(const SourceSpec& spec) : FrameSource(spec.text) {
    grabber_.setDevice(spec.target);
    if (const unsigned w = wholeOption(spec, "width")) grabber_.setWidth(w);
    if (const unsigned h = wholeOption(spec, "height")) grabber_.setHeight(h);
    const double fps = spec.positive("fps", 25.0);
    if (fps != 25.0 && fps != 50.0) throw InputError("frame source '" + spec.text + "': fps=" + spec.options.at("fps") + " (vpV4l2Grabber streams at 25 or 50)");
    grabber_.setFramerate(fps == 50.0 ? vpV4l2Grabber::framerate_50fps : vpV4l2Grabber::framerate_25fps);
    try {
      grabber_.open(first_);
    } catch (const vpException& e) {
      throw InputError("frame source '" + spec.text + "': the device does not stream: " + e.getStringMessage());
    }
  }
  FrameClock clock() const override { return FrameClock::Driver; }
  std::optional<CapturedFrame> next() override {
    vpImage<unsigned char> I;
    struct timeval stamp {};
    try {
      grabber_.acquire(I, stamp);
    } catch (const vpException& e) {
      skip(count_++, "the device returned no frame: " + e.getStringMessage());
      return std::nullopt;
    }
    return deliver(count_++, static_cast<double>(stamp.tv_sec) + 1e-6 * static_cast<double>(stamp.tv_usec), std::move(I));
  }

 private:
  vpV4l2Grabber grabber_;
  vpImage<unsigned char> first_;
  int count_ = 0;
};
#endif

#ifdef VISP_HAVE_DC1394
class Dc1394Source : public FrameSource {
 public:
  Dc1394Source(const SourceSpec& spec, std::uint64_t guid) : FrameSource(spec.text) {
    try {
      grabber_ = std::make_unique<vp1394TwoGrabber>(false);
      if (grabber_->getNumCameras() == 0) throw InputError("frame source '" + spec.text + "': no IEEE 1394 camera on the bus");
      if (guid != 0) grabber_->setCamera(guid);
      grabber_->open(first_);
    } catch (const vpException& e) {
      throw InputError("frame source '" + spec.text + "': no IEEE 1394 camera to stream from: " + e.getStringMessage());
    }
  }
  FrameClock clock() const override { return FrameClock::Driver; }
  std::optional<CapturedFrame> next() override {
    vpImage<unsigned char> I;
    std::uint64_t stamp_us = 0;
    std::uint32_t id = 0;
    try {
      grabber_->acquire(I, stamp_us, id);
    } catch (const vpException& e) {
      skip(count_++, "the camera returned no frame: " + e.getStringMessage());
      return std::nullopt;
    }
    return deliver(count_++, 1e-6 * static_cast<double>(stamp_us), std::move(I));
  }

 private:
  std::unique_ptr<vp1394TwoGrabber> grabber_;
  vpImage<unsigned char> first_;
  int count_ = 0;
};
#endif

}  // namespace

std::unique_ptr<FrameSource> openV4l2(const SourceSpec& spec) {
  spec.allowOnly({"width", "height", "fps"});
  std::error_code ec;
  if (!std::filesystem::exists(spec.target, ec)) {
    throw InputError("frame source '" + spec.text + "': no device '" + spec.target + "' (a V4L2 camera shows as /dev/videoN: ls /dev/video*)");
  }
#ifdef VISP_HAVE_V4L2
  return std::make_unique<V4l2Source>(spec);
#else
  throw InputError("frame source '" + spec.text + "': this ViSP was built without V4L2");
#endif
}

std::unique_ptr<FrameSource> openDc1394(const SourceSpec& spec) {
  spec.allowOnly({});
  char* end = nullptr;
  const unsigned long long guid = std::strtoull(spec.target.c_str(), &end, 16);
  if (end == spec.target.c_str() || *end != '\0') {
    throw InputError("frame source '" + spec.text + "': GUID '" + spec.target + "' (expected a hexadecimal camera GUID, 0 for the first camera)");
  }
#ifdef VISP_HAVE_DC1394
  return std::make_unique<Dc1394Source>(spec, guid);
#else
  throw InputError("frame source '" + spec.text + "': this ViSP was built without libdc1394");
#endif
}

}  // namespace asv::capture
