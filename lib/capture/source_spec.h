// SPDX-License-Identifier: GPL-2.0-or-later
// The text of a frame source, "kind:target[?key=value&...]", taken apart; and the sources that read
// files and devices (frame_source.cpp, devices.cpp), made by openFrameSource.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "capture/frame_source.h"

namespace asv::capture {

struct SourceSpec {
  std::string text;  ///< as given, for messages
  std::string kind, target;
  std::map<std::string, std::string> options;
  /// A positive number option, or `fallback` when it is absent; throws naming it otherwise.
  double positive(const std::string& key, double fallback) const;
  /// Throws asv::InputError for an option not in `allowed`.
  void allowOnly(std::initializer_list<const char*> allowed) const;
};

/// Throws asv::InputError for text without "kind:" or with a malformed option list.
SourceSpec parseSourceSpec(const std::string& text);

std::unique_ptr<FrameSource> openImages(const SourceSpec& spec);
std::unique_ptr<FrameSource> openVideo(const SourceSpec& spec);
std::unique_ptr<FrameSource> openV4l2(const SourceSpec& spec);
std::unique_ptr<FrameSource> openDc1394(const SourceSpec& spec);

}  // namespace asv::capture
