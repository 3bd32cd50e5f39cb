// SPDX-License-Identifier: GPL-2.0-or-later
#include "messaging/wire.h"

#include <cstring>
#include <map>

#include "messaging/types.h"

namespace asv::msg {
namespace {

int wireSize(WireType t) {
  switch (t) {
    case WireType::Int8: case WireType::Byte: case WireType::Boolean: return 1;
    case WireType::Int16: return 2;
    case WireType::Int32: case WireType::Float: return 4;
    case WireType::Int64: case WireType::Double: return 8;
    default: return 0;
  }
}

std::int64_t readInt(const std::uint8_t* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  const int bits = 8 * bytes;
  if (bits > 0 && bits < 64 && (v >> (bits - 1)) & 1u) v |= ~((std::uint64_t(1) << bits) - 1);  // sign-extend
  return static_cast<std::int64_t>(v);
}

}  // namespace

long walkStruct(const StructSchema& schema, const std::uint8_t* buf, long len, std::string& why) {
  long pos = 0;
  std::map<std::string, std::int64_t> ints;  // integer scalars seen so far (array lengths)
  for (const FieldSchema& f : schema.fields) {
    const std::string where = std::string(schema.name) + "." + f.name;
    std::int64_t count = f.fixed;
    if (f.count) {
      const auto it = ints.find(f.count);
      if (it == ints.end()) {
        why = where + ": schema error, length field " + f.count + " not seen";
        return -1;
      }
      count = it->second;
      if (count < 0 || count > f.max_count) {
        why = where + ": length " + f.count + " = " + std::to_string(count) + " outside 0.." + std::to_string(f.max_count);
        return -1;
      }
    }
    if (f.type != WireType::String && f.type != WireType::Struct) {
      const long w = wireSize(f.type);
      if (len - pos < w * count) {
        why = where + ": truncated (" + std::to_string(w * count) + " bytes needed after " + std::to_string(pos) + ", " +
              std::to_string(len - pos) + " left)";
        return -1;
      }
      if (count == 1 && !f.count && w <= 8 && f.type != WireType::Float && f.type != WireType::Double) {
        ints[f.name] = readInt(buf + pos, static_cast<int>(w));
      }
      for (std::int64_t i = 0; f.type == WireType::Boolean && i < count; ++i) {
        if (buf[pos + i] > 1) {
          why = where + ": boolean byte " + std::to_string(buf[pos + i]);
          return -1;
        }
      }
      pos += w * count;
      continue;
    }
    for (std::int64_t i = 0; i < count; ++i) {
      if (f.type == WireType::String) {
        if (len - pos < 4) {
          why = where + ": truncated (string length)";
          return -1;
        }
        const std::int64_t n = readInt(buf + pos, 4);
        pos += 4;
        if (n < 1 || n > f.max_string + 1 || n > len - pos) {
          why = where + ": string length " + std::to_string(n) + " outside 1.." + std::to_string(f.max_string + 1) +
                " or past the end of the message";
          return -1;
        }
        if (buf[pos + n - 1] != 0 || std::memchr(buf + pos, 0, static_cast<std::size_t>(n - 1)) != nullptr) {
          why = where + ": string not NUL-terminated, or a NUL inside it";
          return -1;
        }
        pos += n;
      } else {
        const long n = walkStruct(*f.nested, buf + pos, len - pos, why);
        if (n < 0) return -1;
        pos += n;
      }
    }
  }
  return pos;
}

// ---- schemas: one per lcm_types/*.lcm, field for field --------------------------------------------

namespace {
using W = WireType;
const StructSchema kTagDetection{"tag_detection_t",
                                 {{"id", W::Int32}, {"corner_u", W::Double, 4}, {"corner_v", W::Double, 4},
                                  {"center_u", W::Double}, {"center_v", W::Double}}};
}  // namespace

template <>
const StructSchema& schemaOf<asv::joint_state_t>() {
  static const StructSchema s{"joint_state_t",
                              {{"utime", W::Int64}, {"seq", W::Int64}, {"num_joints", W::Int32},
                               {"position", W::Double, 0, "num_joints", kMaxJoints},
                               {"velocity", W::Double, 0, "num_joints", kMaxJoints}, {"stopped", W::Int8}}};
  return s;
}
template <>
const StructSchema& schemaOf<asv::joint_command_t>() {
  static const StructSchema s{"joint_command_t",
                              {{"utime", W::Int64}, {"seq", W::Int64}, {"pose_utime", W::Int64}, {"num_joints", W::Int32},
                               {"velocity", W::Double, 0, "num_joints", kMaxJoints}}};
  return s;
}
template <>
const StructSchema& schemaOf<asv::tag_detection_t>() {
  return kTagDetection;
}
template <>
const StructSchema& schemaOf<asv::image_features_t>() {
  static const StructSchema s{"image_features_t",
                              {{"utime", W::Int64}, {"seq", W::Int64}, {"latency_us", W::Int64}, {"camera", W::Int8}, {"width", W::Int32},
                               {"height", W::Int32}, {"num_detections", W::Int32},
                               {"detections", W::Struct, 0, "num_detections", kMaxDetections, &kTagDetection}}};
  return s;
}
template <>
const StructSchema& schemaOf<asv::pose_t>() {
  static const StructSchema s{"pose_t",
                              {{"utime", W::Int64}, {"seq", W::Int64}, {"latency_us", W::Int64}, {"parent_frame", W::String}, {"child_frame", W::String},
                               {"position", W::Double, 3}, {"orientation", W::Double, 4}, {"valid", W::Int8}, {"num_cameras", W::Int8}}};
  return s;
}
template <>
const StructSchema& schemaOf<asv::servo_status_t>() {
  static const StructSchema s{"servo_status_t",
                              {{"utime", W::Int64}, {"seq", W::Int64}, {"pose_utime", W::Int64}, {"pose_age_us", W::Int64}, {"state", W::Int8},
                               {"converged", W::Int8}, {"translation_error_m", W::Double}, {"rotation_error_rad", W::Double},
                               {"camera_velocity", W::Double, 6}, {"iterations", W::Int32}, {"stale_poses", W::Int32},
                               {"decode_errors", W::Int32}, {"lost_poses", W::Int32}, {"lost_joint_states", W::Int32}}};
  return s;
}
template <>
const StructSchema& schemaOf<asv::target_state_t>() {
  static const StructSchema s{"target_state_t",
                              {{"utime", W::Int64}, {"seq", W::Int64}, {"latency_us", W::Int64}, {"valid", W::Int8}, {"seen", W::Int8}, {"num_cameras", W::Int8},
                               {"position", W::Double, 3}, {"orientation", W::Double, 4}, {"velocity", W::Double, 3},
                               {"angular_velocity", W::Double, 3}, {"position_covariance", W::Double, 36}, {"rotation_covariance", W::Double, 36}}};
  return s;
}
template <>
const StructSchema& schemaOf<asv::image_t>() {
  static const StructSchema s{"image_t",
                              {{"utime", W::Int64}, {"seq", W::Int64}, {"camera", W::Int8}, {"width", W::Int32}, {"height", W::Int32},
                               {"row_stride", W::Int32}, {"size", W::Int32}, {"data", W::Byte, 0, "size", kMaxImageBytes}}};
  return s;
}

}  // namespace asv::msg
