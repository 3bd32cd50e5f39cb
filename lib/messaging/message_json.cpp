// SPDX-License-Identifier: GPL-2.0-or-later
#include "messaging/message_json.h"

#include <vector>

#include "geometry/error.h"
#include "messaging/codec.h"
#include "messaging/wire.h"

namespace asv::msg {
namespace {
template <class A>
std::vector<double> arr(const A& a, int n) {
  return std::vector<double>(a, a + n);
}

}  // namespace

nlohmann::json messageJson(const void* data, long size) {
  std::string why;
  const std::int64_t hash = typeHash(data, size);
  const auto fail = [&](const char* type) { return nlohmann::json{{"type", type}, {"error", why}, {"bytes", size}}; };
  if (hash == asv::joint_state_t::getHash()) {
    asv::joint_state_t m;
    if (!safeDecode(data, size, m, why)) return fail("joint_state_t");
    return {{"type", "joint_state_t"}, {"utime", m.utime}, {"seq", m.seq}, {"position_rad", m.position}, {"velocity_rad_s", m.velocity},
            {"stopped", m.stopped}};
  }
  if (hash == asv::joint_command_t::getHash()) {
    asv::joint_command_t m;
    if (!safeDecode(data, size, m, why)) return fail("joint_command_t");
    return {{"type", "joint_command_t"}, {"utime", m.utime}, {"seq", m.seq}, {"pose_utime", m.pose_utime}, {"velocity_rad_s", m.velocity}};
  }
  if (hash == asv::image_features_t::getHash()) {
    asv::image_features_t m;
    if (!safeDecode(data, size, m, why)) return fail("image_features_t");
    nlohmann::json d = nlohmann::json::array();
    for (const auto& t : m.detections) {
      d.push_back({{"id", t.id}, {"corner_u", arr(t.corner_u, 4)}, {"corner_v", arr(t.corner_v, 4)}, {"center", {t.center_u, t.center_v}}});
    }
    return {{"type", "image_features_t"}, {"utime", m.utime}, {"seq", m.seq}, {"latency_us", m.latency_us}, {"camera", m.camera},
            {"width", m.width}, {"height", m.height}, {"detections", d}};
  }
  if (hash == asv::pose_t::getHash()) {
    asv::pose_t m;
    if (!safeDecode(data, size, m, why)) return fail("pose_t");
    return {{"type", "pose_t"},           {"utime", m.utime}, {"seq", m.seq}, {"latency_us", m.latency_us},
            {"parent_frame", m.parent_frame}, {"child_frame", m.child_frame}, {"translation_m", arr(m.position, 3)},
            {"quaternion_wxyz", arr(m.orientation, 4)}, {"valid", m.valid}, {"num_cameras", m.num_cameras}};
  }
  if (hash == asv::servo_status_t::getHash()) {
    asv::servo_status_t m;
    if (!safeDecode(data, size, m, why)) return fail("servo_status_t");
    try {
      validate(m);
    } catch (const InputError& e) {
      why = e.what();
      return fail("servo_status_t");
    }
    const char* state = toString(static_cast<ServoState>(m.state));
    return {{"type", "servo_status_t"}, {"utime", m.utime}, {"seq", m.seq}, {"pose_utime", m.pose_utime}, {"pose_age_us", m.pose_age_us}, {"state", state},
            {"converged", m.converged}, {"translation_error_m", m.translation_error_m}, {"rotation_error_rad", m.rotation_error_rad},
            {"camera_velocity", arr(m.camera_velocity, 6)}, {"iterations", m.iterations}, {"stale_poses", m.stale_poses},
            {"decode_errors", m.decode_errors}, {"lost_poses", m.lost_poses}, {"lost_joint_states", m.lost_joint_states}};
  }
  if (hash == asv::target_state_t::getHash()) {
    asv::target_state_t m;
    if (!safeDecode(data, size, m, why)) return fail("target_state_t");
    try {
      fromMessage(m);
    } catch (const InputError& e) {
      why = e.what();
      return fail("target_state_t");
    }
    return {{"type", "target_state_t"}, {"utime", m.utime}, {"seq", m.seq}, {"latency_us", m.latency_us}, {"valid", m.valid}, {"seen", m.seen}, {"num_cameras", m.num_cameras},
            {"translation_m", arr(m.position, 3)}, {"quaternion_wxyz", arr(m.orientation, 4)}, {"velocity_m_s", arr(m.velocity, 3)},
            {"angular_velocity_rad_s", arr(m.angular_velocity, 3)}, {"position_covariance", arr(m.position_covariance, 36)},
            {"rotation_covariance", arr(m.rotation_covariance, 36)}};
  }
  if (hash == asv::image_t::getHash()) {
    asv::image_t m;
    if (!safeDecode(data, size, m, why)) return fail("image_t");
    return {{"type", "image_t"}, {"utime", m.utime}, {"seq", m.seq}, {"camera", m.camera}, {"width", m.width}, {"height", m.height},
            {"bytes", m.size}};
  }
  return {{"type", "unknown"}, {"bytes", size}};
}


nlohmann::json countersJson(const NodeCounters& c) {
  return {{"received", c.received}, {"decode_errors", c.decode_errors}, {"invalid", c.invalid},
          {"stale", c.stale},       {"published", c.published},         {"last_error", c.last_error}};
}

}  // namespace asv::msg
