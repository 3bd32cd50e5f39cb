// SPDX-License-Identifier: GPL-2.0-or-later
#include "messaging/channels.h"

#include <algorithm>
#include <cctype>

#include "geometry/error.h"

namespace asv::msg {

std::vector<std::pair<std::string, std::string>> Channels::list() const {
  return {{"joint_state", joint_state}, {"joint_command", joint_command}, {"features1", features1}, {"features2", features2},
          {"image1", image1},           {"image2", image2},               {"target_pose", target_pose}, {"servo_status", servo_status},
          {"target_state", target_state}, {"truth", truth}, {"camera_joint_state", camera_joint_state},
          {"camera_joint_command", camera_joint_command}};
}

void Channels::set(const std::string& kv) {
  const std::size_t eq = kv.find('=');
  if (eq == std::string::npos) throw InputError("--channel '" + kv + "': expected KEY=NAME");
  const std::string key = kv.substr(0, eq), name = kv.substr(eq + 1);
  if (name.empty() || name.size() > 63) throw InputError("--channel " + key + ": a channel name of 1..63 characters, not '" + name + "'");
  const auto bad = std::find_if(name.begin(), name.end(), [](char c) {
    return !(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '/' || c == '.');
  });
  if (bad != name.end()) throw InputError("--channel " + key + ": '" + name + "' has a character other than letters, digits, _ - / .");
  std::string* slot = key == "joint_state"     ? &joint_state
                      : key == "joint_command" ? &joint_command
                      : key == "features1"     ? &features1
                      : key == "features2"     ? &features2
                      : key == "image1"        ? &image1
                      : key == "image2"        ? &image2
                      : key == "target_pose"   ? &target_pose
                      : key == "servo_status"  ? &servo_status
                      : key == "target_state"  ? &target_state
                      : key == "truth"         ? &truth
                      : key == "camera_joint_state"   ? &camera_joint_state
                      : key == "camera_joint_command" ? &camera_joint_command
                                               : nullptr;
  if (!slot) {
    std::string keys;
    for (const auto& [k, v] : list()) keys += (keys.empty() ? "" : ", ") + k;
    throw InputError("--channel: unknown key '" + key + "' (one of " + keys + ")");
  }
  *slot = name;
}

Channels Channels::withOverrides(const std::vector<std::string>& overrides) {
  Channels c;
  for (const std::string& kv : overrides) c.set(kv);
  return c;
}

}  // namespace asv::msg
