// SPDX-License-Identifier: GPL-2.0-or-later
#include "messaging/udpm_guard.h"

#include <arpa/inet.h>
#include <dirent.h>
#include <dlfcn.h>
#include <linux/filter.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <exception>

#include "geometry/error.h"
#include "messaging/lcm_url.h"

namespace asv::msg {
namespace {
constexpr std::uint32_t kFragmentMagic = 0x4C433033;  // "LC03"
constexpr unsigned short kFilterLength = 9;

/// True if `fd` carries a filter of our program's length (SO_GET_FILTER with a zero length returns
/// the attached program's length, Linux >= 3.8).
bool hasOurFilter(int fd) {
  socklen_t len = 0;
  if (getsockopt(fd, SOL_SOCKET, SO_GET_FILTER, nullptr, &len) != 0) return false;
  return len == kFilterLength;
}
}  // namespace

bool isInetDatagramSocket(int fd) {
  int type = 0, domain = 0;
  socklen_t len = sizeof(type);
  if (getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &len) != 0 || type != SOCK_DGRAM) return false;
  len = sizeof(domain);
  return getsockopt(fd, SOL_SOCKET, SO_DOMAIN, &domain, &len) == 0 && domain == AF_INET;
}

void attachUdpmFilter(int fd) {
  // Socket filters on UDP see the datagram from its UDP header: the LCM header starts at byte 8.
  // LC03 header: magic, seqno, msg_size, fragment_offset (big-endian u32), fragment_no, n_fragments.
  // A load past the end of a datagram makes the filter return 0 (drop): truncated fragments go too.
  sock_filter code[] = {
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, 8),                            // 0: A = magic
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, kFragmentMagic, 0, 5),        // 1: a fragment? else accept
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, 16),                           // 2: A = msg_size
      BPF_JUMP(BPF_JMP | BPF_JGT | BPF_K, kMaxWireMessageBytes, 4, 0),  // 3: too large: drop
      BPF_STMT(BPF_MISC | BPF_TAX, 0),                                  // 4: X = msg_size
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, 20),                           // 5: A = fragment_offset
      BPF_JUMP(BPF_JMP | BPF_JGT | BPF_X, 0, 1, 0),                     // 6: offset > size: drop
      BPF_STMT(BPF_RET | BPF_K, 0xFFFFFFFFu),                           // 7: accept
      BPF_STMT(BPF_RET | BPF_K, 0),                                     // 8: drop
  };
  static_assert(sizeof(code) / sizeof(code[0]) == kFilterLength, "kFilterLength is the program's length");
  sock_fprog prog{kFilterLength, code};
  if (setsockopt(fd, SOL_SOCKET, SO_ATTACH_FILTER, &prog, sizeof(prog)) != 0) {
    throw Error(std::string("LCM udpm guard: SO_ATTACH_FILTER failed: ") + std::strerror(errno));
  }
}

int guardUdpmReceive(const std::string& url) {
  const LcmUrl u = parseLcmUrl(url);
  if (u.scheme != "udpm") return 0;
  const int port = u.port;
  DIR* dir = opendir("/proc/self/fd");
  if (!dir) throw Error(std::string("LCM udpm guard: cannot list /proc/self/fd: ") + std::strerror(errno));
  int guarded = 0;
  while (const dirent* e = readdir(dir)) {
    char* end = nullptr;
    const long fd = std::strtol(e->d_name, &end, 10);
    if (end == e->d_name || *end != '\0' || fd == dirfd(dir)) continue;
    struct stat st {};
    if (fstat(static_cast<int>(fd), &st) != 0 || !S_ISSOCK(st.st_mode) || !isInetDatagramSocket(static_cast<int>(fd))) continue;
    sockaddr_in addr{};
    socklen_t len = sizeof(addr);
    if (getsockname(static_cast<int>(fd), reinterpret_cast<sockaddr*>(&addr), &len) != 0 || addr.sin_family != AF_INET) continue;
    if (ntohs(addr.sin_port) != port) continue;
    try {
      // Normally attached already, by bind() below, before the socket could receive anything.
      if (!hasOurFilter(static_cast<int>(fd))) attachUdpmFilter(static_cast<int>(fd));
    } catch (...) {
      closedir(dir);
      throw;
    }
    ++guarded;
  }
  closedir(dir);
  if (guarded == 0) {
    throw Error("LCM udpm guard: no UDP socket of this process is bound to port " + std::to_string(port) +
                " (subscribe before guarding)");
  }
  return guarded;
}

}  // namespace asv::msg

// LCM opens and binds its udpm receive socket inside liblcm (on the first subscription), and
// datagrams queue from the bind on: a filter attached afterwards would leave a window in which a
// hostile fragment reaches LCM. This process's bind() - the one liblcm resolves to, since the
// executable's definition comes first - attaches the filter to every IPv4 datagram socket before
// binding it. The filter drops only LCM fragments with impossible sizes, so other UDP traffic of
// the process is unaffected.
extern "C" int bind(int fd, const struct sockaddr* addr, socklen_t len) {
  using BindFn = int (*)(int, const struct sockaddr*, socklen_t);
  static const BindFn real = reinterpret_cast<BindFn>(dlsym(RTLD_NEXT, "bind"));
  if (!real) {
    errno = ENOSYS;
    return -1;
  }
  if (addr && addr->sa_family == AF_INET && asv::msg::isInetDatagramSocket(fd)) {
    try {
      asv::msg::attachUdpmFilter(fd);
    } catch (const std::exception&) {
      errno = EACCES;  // never bind an unguarded socket
      return -1;
    }
  }
  return real(fd, addr, len);
}
