// SPDX-License-Identifier: GPL-2.0-or-later
// LCM provider URLs, parsed and checked once: the scheme asv accepts, and for udpm:// the group,
// port and options LCM 1.3.1 understands.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace asv::msg {

/// LCM's own default when neither a URL nor $LCM_DEFAULT_URL is given.
constexpr const char* kLcmDefaultUrl = "udpm://239.255.76.67:7667";

struct LcmUrl {
  std::string url;     ///< as given, or $LCM_DEFAULT_URL / LCM's default for an empty one
  std::string scheme;  ///< udpm, memq or file
  std::string group;   ///< udpm: the IPv4 multicast group
  int port = 0;        ///< udpm: 1-65535
  std::vector<std::pair<std::string, std::string>> options;  ///< udpm: key=value after '?', in order

  bool hasOption(const std::string& key) const;
};

/// Parses `url` ("" means $LCM_DEFAULT_URL, else LCM's default). Throws asv::InputError naming
/// the URL and what was expected for a scheme other than udpm, memq and file (tcpq aborts
/// without a hub), and for a udpm URL whose group is not an IPv4 multicast address, whose port is
/// not 1-65535, or whose options are not ttl (0-255), recv_buf_size (> 0) or transmit_only.
LcmUrl parseLcmUrl(const std::string& url);

}  // namespace asv::msg
