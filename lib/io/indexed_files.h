// SPDX-License-Identifier: GPL-2.0-or-later
// Files named by a printf-style pattern with one integer field (`pose_cPo_%d.yaml`, `img-%04d.png`).
#pragma once

#include <map>
#include <string>

namespace asv::io {

/// The existing files matching `pattern`, by index, found by listing the pattern's directory.
/// Throws asv::InputError for a pattern without exactly one integer field or a missing directory.
std::map<int, std::string> expandIndexedPattern(const std::string& pattern);

/// `path` as written in `base_file`: relative paths are taken from the folder of `base_file`.
std::string resolveRelative(const std::string& base_file, const std::string& path);

}  // namespace asv::io
