// SPDX-License-Identifier: GPL-2.0-or-later
// Checked access to YAML fields: every failure names the file, the field path and what was expected.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/pose.h"

namespace asv::io {

/// A YAML node with the file and the path that led to it, for error messages.
class Field {
 public:
  Field(const YAML::Node& node, std::string file, std::string path) : node_(node), file_(std::move(file)), path_(std::move(path)) {}

  /// Parses `file`; throws asv::InputError if it is missing, empty or not valid YAML.
  static Field load(const std::string& file);

  bool has(const std::string& key) const;
  Field operator[](const std::string& key) const;  ///< throws if the key is missing
  Field operator[](std::size_t index) const;       ///< throws if out of range / not a sequence
  std::size_t size() const;                        ///< number of elements; throws if not a sequence

  double number() const;                                ///< finite double, or throws
  double number(double min, double max) const;          ///< finite double in [min, max], or throws
  std::string text() const;
  bool boolean() const;                                 ///< true or false, or throws
  Eigen::Vector3d vector3() const;                      ///< sequence of 3 finite numbers
  Eigen::VectorXd vector(std::size_t n) const;          ///< sequence of n finite numbers
  /// {translation_m: [x,y,z], quaternion_wxyz: [w,x,y,z]} or {translation_m, theta_u_rad} or
  /// {translation_m, rotation_matrix: [[...], [...], [...]]} or {translation_mm, euler_xyz_deg}
  /// (fixed-axis XYZ, docs/math.md §0).
  Pose pose() const;
  /// 3 rows of 3 numbers forming a rotation (orthonormal within 1e-6, det +1), or throws.
  Quaternion rotationMatrix() const;
  /// `R` as a quaternion if it is a rotation (as above); else fails naming this field and `what`.
  Quaternion checkedRotation(const Eigen::Matrix3d& R, const std::string& what) const;

  /// Throws asv::InputError naming the first key of this mapping that is not in `allowed` (a
  /// misspelt option must not be silently ignored), and listing the allowed ones.
  void allowOnly(const std::vector<std::string>& allowed) const;
  [[noreturn]] void fail(const std::string& expected) const;
  const std::string& path() const { return path_; }
  const YAML::Node& node() const { return node_; }

 private:
  YAML::Node node_;
  std::string file_;
  std::string path_;
};

/// Emits a pose as {translation_m, quaternion_wxyz} with 17 significant digits.
void emitPose(YAML::Emitter& out, const Pose& p);

}  // namespace asv::io
