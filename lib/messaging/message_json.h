// SPDX-License-Identifier: GPL-2.0-or-later
// asv's LCM messages as JSON (asv echo, logs read from Python): one object per message, recognised
// by its type hash and decoded by the schema-checked decoder.
#pragma once

#include <nlohmann/json.hpp>

#include "messaging/node.h"

namespace asv::msg {

/// The message in `data` as {"type": "pose_t", "utime": ..., ...}; a malformed one as
/// {"type", "error", "bytes"}, a type that is not ours as {"type": "unknown", "bytes"}. Never throws
/// on the message's content.
nlohmann::json messageJson(const void* data, long size);

/// A node's message counters: {"received", "decode_errors", "invalid", "stale", "published", "last_error"}.
nlohmann::json countersJson(const NodeCounters& c);

}  // namespace asv::msg
