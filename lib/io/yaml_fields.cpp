// SPDX-License-Identifier: GPL-2.0-or-later
#include "io/yaml_fields.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <fstream>
#include <sstream>

#include "geometry/error.h"
#include "geometry/units.h"

namespace asv::io {

Field Field::load(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file + ": cannot open file (missing or unreadable)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (buffer.str().find_first_not_of(" \t\r\n") == std::string::npos) throw InputError(file + ": file is empty");
  try {
    YAML::Node root = YAML::Load(buffer.str());
    if (!root.IsMap()) throw InputError(file + ": expected a YAML mapping at the top level");
    return {root, file, ""};
  } catch (const YAML::Exception& e) {
    throw InputError(file + ": not valid YAML: " + e.what());
  }
}

void Field::fail(const std::string& expected) const {
  std::ostringstream msg;
  msg << file_ << ": field '" << (path_.empty() ? "<root>" : path_) << "': expected " << expected;
  if (node_.IsDefined() && node_.IsScalar()) msg << ", got '" << node_.Scalar() << "'";
  throw InputError(msg.str());
}

void Field::allowOnly(const std::vector<std::string>& allowed) const {
  if (!node_.IsMap()) fail("a mapping");
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar()) fail("keys that are plain names (a '?' complex key is not one)");
    const std::string key = kv.first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string expected = "a known key (unknown key '" + key + "'; allowed:";
    for (const std::string& a : allowed) expected.append(" ").append(a);
    expected += ")";
    Field(kv.second, file_, path_.empty() ? key : path_ + "." + key).fail(expected);
  }
}

bool Field::has(const std::string& key) const { return node_.IsMap() && node_[key].IsDefined(); }

Field Field::operator[](const std::string& key) const {
  const std::string child = path_.empty() ? key : path_ + "." + key;
  if (!node_.IsMap()) fail("a mapping containing '" + key + "'");
  YAML::Node n = node_[key];
  if (!n.IsDefined() || n.IsNull()) Field(n, file_, child).fail("a value (field is missing)");
  return {n, file_, child};
}

Field Field::operator[](std::size_t index) const {
  if (!node_.IsSequence()) fail("a sequence");
  if (index >= node_.size()) fail("at least " + std::to_string(index + 1) + " elements");
  return {node_[index], file_, path_ + "[" + std::to_string(index) + "]"};
}

std::size_t Field::size() const {
  if (!node_.IsSequence()) fail("a sequence");
  return node_.size();
}

double Field::number() const {
  if (!node_.IsScalar()) fail("a number");
  double v = 0.0;
  try {
    v = node_.as<double>();
  } catch (const YAML::Exception&) {
    fail("a number");
  }
  if (!std::isfinite(v)) fail("a finite number");
  return v;
}

double Field::number(double min, double max) const {
  const double v = number();
  if (v < min || v > max) {
    std::ostringstream msg;
    msg << "a number in [" << min << ", " << max << "]";
    fail(msg.str());
  }
  return v;
}

std::string Field::text() const {
  if (!node_.IsScalar()) fail("a string");
  return node_.Scalar();
}

bool Field::boolean() const {
  const std::string v = text();
  if (v != "true" && v != "false") fail("true or false");
  return v == "true";
}

Eigen::VectorXd Field::vector(std::size_t n) const {
  if (!node_.IsSequence() || node_.size() != n) fail("a sequence of " + std::to_string(n) + " numbers");
  Eigen::VectorXd v(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) v[static_cast<Eigen::Index>(i)] = (*this)[i].number();
  return v;
}

Eigen::Vector3d Field::vector3() const { return vector(3); }

Quaternion Field::rotationMatrix() const {
  if (!node_.IsSequence() || node_.size() != 3) fail("a rotation matrix as 3 rows of 3 numbers");
  Eigen::Matrix3d R;
  for (std::size_t i = 0; i < 3; ++i) R.row(static_cast<Eigen::Index>(i)) = (*this)[i].vector3().transpose();
  return checkedRotation(R, "");
}

Quaternion Field::checkedRotation(const Eigen::Matrix3d& R, const std::string& what) const {
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(off <= 1e-6) || !(R.determinant() > 0.0)) {
    std::ostringstream msg;
    msg << (what.empty() ? "" : what + " ") << "an orthonormal rotation (|R^T R - I| <= 1e-6, det R = +1); got |R^T R - I| = " << off
        << ", det R = " << R.determinant();
    fail(msg.str());
  }
  return Quaternion::fromRotationMatrix(R);
}

Pose Field::pose() const {
  Eigen::Vector3d t;
  if (has("translation_m")) {
    t = (*this)["translation_m"].vector3();
  } else if (has("translation_mm")) {
    t = (*this)["translation_mm"].vector3() * 1e-3;
  } else {
    fail("a pose with 'translation_m' or 'translation_mm'");
  }
  if (has("quaternion_wxyz")) {
    const Eigen::VectorXd q = (*this)["quaternion_wxyz"].vector(4);
    const Quaternion Q(q[0], q[1], q[2], q[3]);
    if (std::abs(Q.norm() - 1.0) > 1e-6) (*this)["quaternion_wxyz"].fail("a unit quaternion (|q| = 1 within 1e-6)");
    // A quaternion written unit (a rig file, 17 digits) is read back bit for bit: normalising it
    // again could move its last bit, and a pose estimated with it would differ at 1e-12.
    return {std::abs(Q.norm() - 1.0) <= 4 * std::numeric_limits<double>::epsilon() ? Q : Q.normalized(), t};
  }
  if (has("theta_u_rad")) return {Quaternion::fromRotationVector((*this)["theta_u_rad"].vector3()), t};
  if (has("rotation_matrix")) return {(*this)["rotation_matrix"].rotationMatrix(), t};
  if (has("euler_xyz_deg")) {
    const Eigen::Vector3d e = (*this)["euler_xyz_deg"].vector3() * kRadPerDeg;
    return Pose::fromEulerXYZ({e.x(), e.y(), e.z()}, t);
  }
  fail("a rotation as 'quaternion_wxyz', 'theta_u_rad', 'rotation_matrix' or 'euler_xyz_deg'");
}

void emitPose(YAML::Emitter& out, const Pose& p) {
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "translation_m" << YAML::Value << YAML::Flow << YAML::BeginSeq << p.t.x() << p.t.y() << p.t.z()
      << YAML::EndSeq;
  const Quaternion q = p.q.canonical();
  out << YAML::Key << "quaternion_wxyz" << YAML::Value << YAML::Flow << YAML::BeginSeq << q.w << q.x << q.y << q.z
      << YAML::EndSeq;
  out << YAML::EndMap;
}

}  // namespace asv::io
