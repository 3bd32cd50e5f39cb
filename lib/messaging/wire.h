// SPDX-License-Identifier: GPL-2.0-or-later
// Safe decoding of LCM messages. Debian's LCM 1.3.1 generated decode() trusts count and string
// length fields: a hostile one throws (std::length_error, std::bad_alloc) or allocates gigabytes.
// Here each type's layout is described once (a schema mirroring its .lcm file; a test checks it
// against the generated encoder) and the buffer is walked before decode() is called: the type hash,
// every count against its documented maximum and the bytes left, every string length, the NUL of
// every string, and the exact total size. Only a buffer that passes is decoded.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace asv::msg {

enum class WireType : std::uint8_t { Int8, Int16, Int32, Int64, Float, Double, Byte, Boolean, String, Struct };

struct StructSchema;
struct FieldSchema {
  const char* name;
  WireType type;
  int fixed = 1;                        ///< element count of a fixed array (1 for a scalar)
  const char* count = nullptr;          ///< variable array: the integer field (earlier in the struct) holding its length
  std::int64_t max_count = 0;           ///< documented maximum of that length
  const StructSchema* nested = nullptr; ///< type == Struct
  int max_string = 64;                  ///< type == String: characters, NUL excluded
};

struct StructSchema {
  const char* name;
  std::vector<FieldSchema> fields;
};

/// Walks one encoded struct (without its hash) at buf[0, len). Returns the bytes it spans, or -1 with
/// `why` naming the field and the offending value.
long walkStruct(const StructSchema& schema, const std::uint8_t* buf, long len, std::string& why);

/// The schema of an LCM type of ours (specialised for each in wire.cpp).
template <class T>
const StructSchema& schemaOf();

/// The type hash an LCM buffer starts with (8 bytes, big-endian); 0 for a buffer shorter than that.
inline std::int64_t typeHash(const void* data, long size) {
  if (!data || size < 8) return 0;
  std::uint64_t hash = 0;
  for (int i = 0; i < 8; ++i) hash = (hash << 8) | static_cast<const std::uint8_t*>(data)[i];
  return static_cast<std::int64_t>(hash);
}

/// Validates and decodes `size` bytes into `out`. Never throws; false with `why` on any defect.
template <class T>
bool safeDecode(const void* data, long size, T& out, std::string& why) {
  const auto* b = static_cast<const std::uint8_t*>(data);
  if (!data || size < 8) {
    why = std::string(schemaOf<T>().name) + ": " + std::to_string(size) + " bytes, shorter than the type hash";
    return false;
  }
  if (typeHash(data, size) != T::getHash()) {
    why = std::string(schemaOf<T>().name) + ": wrong type hash (another type on this channel?)";
    return false;
  }
  const long n = walkStruct(schemaOf<T>(), b + 8, size - 8, why);
  if (n < 0) return false;
  if (n != size - 8) {
    why = std::string(schemaOf<T>().name) + ": " + std::to_string(size - 8 - n) + " trailing bytes after the message";
    return false;
  }
  try {
    if (out.decode(data, 0, static_cast<int>(size)) != size) {
      why = std::string(schemaOf<T>().name) + ": decode() rejected the buffer";
      return false;
    }
  } catch (const std::exception& e) {
    why = std::string(schemaOf<T>().name) + ": decode() threw: " + e.what();
    return false;
  }
  return true;
}

}  // namespace asv::msg
