// SPDX-License-Identifier: GPL-2.0-or-later
#include "capture/frame_source.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <sstream>

#include "capture/source_spec.h"
#include "geometry/error.h"

namespace asv {

std::string toString(FrameClock clock) {
  switch (clock) {
    case FrameClock::Container: return "container";
    case FrameClock::Rate: return "fps";
    case FrameClock::Driver: return "driver";
  }
  return "?";
}

CapturedFrame FrameSource::deliver(int index, double t_s, vpImage<unsigned char>&& image) {
  ++read_;
  CapturedFrame f;
  f.index = index;
  f.t_s = t_s;
  f.image = std::move(image);
  return f;
}

namespace capture {

double SourceSpec::positive(const std::string& key, double fallback) const {
  const auto it = options.find(key);
  if (it == options.end()) return fallback;
  std::istringstream in(it->second);
  double v = 0.0;
  if (!(in >> v) || !in.eof() || !std::isfinite(v) || v <= 0.0) {
    throw InputError("frame source '" + text + "': " + key + "=" + it->second + " (expected a positive number)");
  }
  return v;
}

void SourceSpec::allowOnly(std::initializer_list<const char*> allowed) const {
  for (const auto& [key, value] : options) {
    bool known = false;
    std::string list;
    for (const char* a : allowed) {
      known = known || key == a;
      list.append(list.empty() ? "" : ", ").append(a);
    }
    if (!known) {
      throw InputError("frame source '" + text + "': unknown option '" + key + "' for " + kind + ":" +
                       (list.empty() ? " it takes none" : " it takes " + list));
    }
  }
}

namespace {
[[noreturn]] void badOption(const std::string& text, const std::string& option) {
  throw InputError("frame source '" + text + "': option '" + option + "' (expected key=value, joined by &)");
}
}  // namespace

SourceSpec parseSourceSpec(const std::string& text) {
  SourceSpec s;
  s.text = text;
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos || colon == 0) {
    throw InputError("frame source '" + text + "': expected KIND:WHAT (images:PATTERN, video:FILE, v4l2:/dev/videoN or dc1394:GUID)");
  }
  s.kind = text.substr(0, colon);
  std::string rest = text.substr(colon + 1);
  const std::size_t q = rest.find('?');
  if (q != std::string::npos) {
    std::istringstream options(rest.substr(q + 1));
    rest.resize(q);
    std::string kv;
    while (std::getline(options, kv, '&')) {
      const std::size_t eq = kv.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == kv.size()) badOption(text, kv);
      s.options[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
  }
  if (rest.empty()) throw InputError("frame source '" + text + "': nothing after '" + s.kind + ":'");
  s.target = rest;
  return s;
}

}  // namespace capture

std::unique_ptr<FrameSource> openFrameSource(const std::string& text) {
  const capture::SourceSpec spec = capture::parseSourceSpec(text);
  if (spec.kind == "images") return capture::openImages(spec);
  if (spec.kind == "video") return capture::openVideo(spec);
  if (spec.kind == "v4l2") return capture::openV4l2(spec);
  if (spec.kind == "dc1394") return capture::openDc1394(spec);
  throw InputError("frame source '" + text + "': unknown kind '" + spec.kind + "' (expected images, video, v4l2 or dc1394)");
}

StereoFrameSource::StereoFrameSource(std::unique_ptr<FrameSource> first, std::unique_ptr<FrameSource> second, double max_skew_s)
    : first_(std::move(first)), second_(std::move(second)), max_skew_s_(max_skew_s) {
  if (!first_ || !second_) throw InputError("stereo source: two sources are needed");
  if (!(max_skew_s >= 0.0) || !std::isfinite(max_skew_s)) {
    throw InputError("stereo source: max skew " + std::to_string(max_skew_s) + " s (expected a finite value >= 0)");
  }
}

std::optional<StereoFrameSource::Pair> StereoFrameSource::next() {
  // Both heads advance in time order. Of two frames too far apart the earlier can have no partner
  // left (every later frame of the other source is later still): it is dropped. Of two within the
  // skew, the earlier is dropped when its source's next frame is nearer to the later one.
  const auto fill = [](std::deque<CapturedFrame>& q, FrameSource& s, std::size_t n) {
    while (q.size() < n) {
      std::optional<CapturedFrame> f = s.next();
      if (!f) return false;
      q.push_back(std::move(*f));
    }
    return true;
  };
  for (;;) {
    if (!fill(a_, *first_, 1) || !fill(b_, *second_, 1)) return std::nullopt;
    const double dt = a_.front().t_s - b_.front().t_s;
    if (std::abs(dt) > max_skew_s_) {
      (dt < 0 ? a_ : b_).pop_front();
      ++unpaired_[dt < 0 ? 0 : 1];
      continue;
    }
    // The later frame's partner may be the next frame of the earlier one's source instead.
    std::deque<CapturedFrame>& earlier = dt < 0 ? a_ : b_;
    FrameSource& earlier_source = dt < 0 ? *first_ : *second_;
    const double t_later = std::max(a_.front().t_s, b_.front().t_s);
    if (fill(earlier, earlier_source, 2) && std::abs(earlier[1].t_s - t_later) < std::abs(dt)) {
      earlier.pop_front();
      ++unpaired_[dt < 0 ? 0 : 1];
      continue;
    }
    Pair p{std::move(a_.front()), std::move(b_.front())};
    a_.pop_front();
    b_.pop_front();
    return p;
  }
}

}  // namespace asv
