// SPDX-License-Identifier: GPL-2.0-or-later
// A guard in front of LCM 1.3.1's udpm receive path.
//
// LCM 1.3.1 checks a fragment with `fragment_offset + fragment_size > message_size` in 32-bit
// arithmetic (lcm_udpm.c; upstream lcm-proj/lcm PR #628): a fragment 0 claiming an offset near
// 2^32 wraps the sum, passes, and memcpy writes ~4 GiB past the heap buffer. One 70-byte datagram
// on the group kills every subscriber (measured: SIGSEGV). The library cannot be patched here
// (Debian's package, no vendored copy), so asv attaches a classic BPF socket filter to LCM's
// receive socket that drops, before LCM sees them, fragments whose message size exceeds
// kMaxWireMessageBytes or whose offset exceeds the message size; with both bounded the sum cannot
// wrap and LCM's own check is sound. Short messages pass unchanged.
#pragma once

#include <cstdint>
#include <string>

namespace asv::msg {

/// The largest LCM message asv accepts on the wire: a 4096x4096 image_t and its header.
constexpr std::uint32_t kMaxWireMessageBytes = 17u * 1024u * 1024u;

/// Checks that every UDP socket of this process bound to the port of `url` (a udpm URL; empty:
/// $LCM_DEFAULT_URL, else LCM's default group and port) carries the filter, and attaches it where
/// not. Call it once the LCM instance has subscribed (LCM opens its receive socket on the first
/// subscription). Returns the number of sockets guarded: 0 for memq:// and file:// URLs. Throws
/// asv::Error for a udpm URL when no such socket exists or the kernel refuses the filter: a node
/// must not run unguarded.
int guardUdpmReceive(const std::string& url);

/// Attaches the filter to one socket. Throws asv::Error when the kernel refuses it. This file also
/// defines the process's bind(): every IPv4 datagram socket (LCM's receive socket among them) gets
/// the filter before it is bound, so no datagram reaches LCM unfiltered.
void attachUdpmFilter(int fd);

/// True for an IPv4 datagram socket.
bool isInetDatagramSocket(int fd);

}  // namespace asv::msg
