// SPDX-License-Identifier: GPL-2.0-or-later
// LCM buffers through safeDecode for every type of ours, then the codecs' validation.
#include "fuzz_common.h"
#include "messaging/codec.h"
#include "messaging/wire.h"

namespace {
template <class T, class F>
void one(const std::uint8_t* data, std::size_t size, F&& validate) {
  T m;
  std::string why;
  if (asv::msg::safeDecode(data, static_cast<long>(size), m, why)) asv::fuzz::expectOnlyAsvErrors([&] { validate(m); });
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace asv::msg;
  // The first 8 bytes are the type hash: let the fuzzer reach every type by rewriting them.
  std::string buf(reinterpret_cast<const char*>(data), size);
  const std::int64_t hashes[] = {asv::joint_state_t::getHash(), asv::joint_command_t::getHash(), asv::image_features_t::getHash(),
                                 asv::pose_t::getHash(),        asv::servo_status_t::getHash(),  asv::image_t::getHash(),
                                 asv::target_state_t::getHash()};
  if (buf.size() >= 9) {
    const std::uint64_t h = static_cast<std::uint64_t>(hashes[static_cast<unsigned char>(buf[8]) % 7]);
    for (int i = 0; i < 8; ++i) buf[static_cast<std::size_t>(i)] = static_cast<char>(h >> (56 - 8 * i));
    buf.erase(8, 1);
  }
  const auto* b = reinterpret_cast<const std::uint8_t*>(buf.data());
  one<asv::joint_state_t>(b, buf.size(), [](const auto& m) { fromMessage(m, 6); });
  one<asv::joint_command_t>(b, buf.size(), [](const auto& m) { fromMessage(m, 6); });
  one<asv::image_features_t>(b, buf.size(), [](const auto& m) { fromMessage(m); });
  one<asv::pose_t>(b, buf.size(), [](const auto& m) { fromMessage(m); });
  one<asv::servo_status_t>(b, buf.size(), [](const auto& m) { validate(m); });
  one<asv::image_t>(b, buf.size(), [](const auto& m) { fromMessage(m); });
  one<asv::target_state_t>(b, buf.size(), [](const auto& m) { fromMessage(m); });
  return 0;
}
