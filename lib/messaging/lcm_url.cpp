// SPDX-License-Identifier: GPL-2.0-or-later
#include "messaging/lcm_url.h"

#include <arpa/inet.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>

#include "geometry/error.h"

namespace asv::msg {
namespace {
[[noreturn]] void fail(const std::string& url, const std::string& what) {
  throw InputError("LCM URL '" + url + "': " + what);
}

/// A decimal integer in [lo, hi], or fail.
long parseInteger(const std::string& url, const std::string& field, const std::string& text, long lo, long hi) {
  char* end = nullptr;
  errno = 0;
  const long v = text.empty() || text[0] == '-' || text[0] == '+' ? lo - 1 : std::strtol(text.c_str(), &end, 10);
  if (errno != 0 || end == nullptr || *end != '\0' || v < lo || v > hi) {
    fail(url, field + " '" + text + "' is not an integer in " + std::to_string(lo) + "-" + std::to_string(hi));
  }
  return v;
}
}  // namespace

bool LcmUrl::hasOption(const std::string& key) const {
  for (const auto& kv : options) {
    if (kv.first == key) return true;
  }
  return false;
}

LcmUrl parseLcmUrl(const std::string& url) {
  LcmUrl out;
  out.url = url;
  if (out.url.empty()) {
    const char* env = std::getenv("LCM_DEFAULT_URL");
    out.url = env && *env ? env : kLcmDefaultUrl;
  }
  const std::string& u = out.url;
  const std::size_t sep = u.find("://");
  out.scheme = sep == std::string::npos ? "" : u.substr(0, sep);
  if (out.scheme != "udpm" && out.scheme != "memq" && out.scheme != "file") {
    fail(u, "expected udpm://GROUP:PORT?ttl=0, memq:// or file://PATH (tcpq aborts without a hub)");
  }
  if (out.scheme != "udpm") return out;

  const std::string rest = u.substr(sep + 3);
  const std::size_t q = rest.find('?');
  const std::string address = rest.substr(0, q);
  const std::size_t colon = address.find(':');
  out.group = address.substr(0, colon);
  if (out.group.empty()) out.group = "239.255.76.67";
  in_addr a{};
  if (inet_pton(AF_INET, out.group.c_str(), &a) != 1) fail(u, "group '" + out.group + "' is not an IPv4 address");
  if ((ntohl(a.s_addr) >> 28) != 0xE) fail(u, "group '" + out.group + "' is not a multicast address (224.0.0.0-239.255.255.255)");
  out.port = colon == std::string::npos ? 7667 : static_cast<int>(parseInteger(u, "port", address.substr(colon + 1), 1, 65535));

  if (q == std::string::npos || q + 1 == rest.size()) return out;  // no options, or a bare '?'
  std::size_t begin = q + 1;
  while (begin <= rest.size()) {
    const std::size_t amp = std::min(rest.find('&', begin), rest.size());
    const std::string kv = rest.substr(begin, amp - begin);
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) fail(u, "option '" + kv + "' is not key=value");
    const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
    if (key == "ttl") {
      parseInteger(u, "ttl", value, 0, 255);
    } else if (key == "recv_buf_size") {
      parseInteger(u, "recv_buf_size", value, 1, 1L << 30);
    } else if (key == "transmit_only") {
      if (value != "true" && value != "false") fail(u, "transmit_only '" + value + "' is not true or false");
    } else {
      fail(u, "unknown option '" + key + "' (udpm takes ttl, recv_buf_size, transmit_only)");
    }
    if (out.hasOption(key)) fail(u, "option '" + key + "' given twice");
    out.options.emplace_back(key, value);
    begin = amp + 1;
  }
  return out;
}

}  // namespace asv::msg
