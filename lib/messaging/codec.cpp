// SPDX-License-Identifier: GPL-2.0-or-later
#include "messaging/codec.h"

#include <cmath>
#include <cstring>

#include "geometry/error.h"
#include "geometry/units.h"

namespace asv::msg {
namespace {

[[noreturn]] void bad(const std::string& where, const std::string& what) { throw InputError(where + ": " + what); }

Eigen::VectorXd vectorOf(const std::vector<double>& v, const std::string& where) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) bad(where + "[" + std::to_string(i) + "]", "not a finite number");
    out[static_cast<Eigen::Index>(i)] = v[i];
  }
  return out;
}

std::vector<double> stdOf(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

void checkJointCount(std::int32_t n, std::size_t dof, const char* type) {
  if (n != static_cast<std::int32_t>(dof)) {
    bad(std::string(type) + ".num_joints", std::to_string(n) + " joints, the robot has " + std::to_string(dof));
  }
}

void checkLatency(const char* field, std::int64_t latency_us) {
  if (latency_us < 0 || latency_us > kMaxLatencyUs) {
    bad(field, std::to_string(latency_us) + " us, expected 0.." + std::to_string(kMaxLatencyUs) + " (a capture's age at publication)");
  }
}

}  // namespace

asv::joint_state_t toMessage(const JointState& s) {
  asv::joint_state_t m;
  m.utime = s.utime;
  m.seq = s.seq;
  m.num_joints = static_cast<std::int32_t>(s.q.size());
  m.position = stdOf(s.q);
  m.velocity = stdOf(s.qdot);
  m.stopped = s.stopped ? 1 : 0;
  return m;
}

JointState fromMessage(const asv::joint_state_t& m, std::size_t dof) {
  checkJointCount(m.num_joints, dof, "joint_state_t");
  JointState s;
  s.utime = m.utime;
  s.seq = m.seq;
  s.q = vectorOf(m.position, "joint_state_t.position");
  s.qdot = vectorOf(m.velocity, "joint_state_t.velocity");
  if (m.stopped != 0 && m.stopped != 1) bad("joint_state_t.stopped", std::to_string(m.stopped) + ", expected 0 or 1");
  s.stopped = m.stopped == 1;
  return s;
}

asv::joint_command_t toMessage(const JointCommand& c) {
  asv::joint_command_t m;
  m.utime = c.utime;
  m.seq = c.seq;
  m.pose_utime = c.pose_utime;
  m.num_joints = static_cast<std::int32_t>(c.qdot.size());
  m.velocity = stdOf(c.qdot);
  return m;
}

JointCommand fromMessage(const asv::joint_command_t& m, std::size_t dof) {
  checkJointCount(m.num_joints, dof, "joint_command_t");
  JointCommand c;
  c.utime = m.utime;
  c.seq = m.seq;
  c.pose_utime = m.pose_utime;
  c.qdot = vectorOf(m.velocity, "joint_command_t.velocity");
  return c;
}

asv::image_features_t toMessage(std::int64_t utime, std::int64_t latency_us, const CameraFeatures& f) {
  asv::image_features_t m;
  m.utime = utime;
  m.seq = f.frame;
  m.latency_us = latency_us;
  m.camera = static_cast<std::int8_t>(f.camera);
  m.width = f.width;
  m.height = f.height;
  for (const TagDetection& d : f.detections) {
    if (d.corners.size() != 4 || static_cast<std::int64_t>(m.detections.size()) >= kMaxDetections) continue;
    asv::tag_detection_t t;
    t.id = d.id;
    t.center_u = t.center_v = 0;
    for (int k = 0; k < 4; ++k) {
      t.corner_u[k] = d.corners[static_cast<std::size_t>(k)].x();
      t.corner_v[k] = d.corners[static_cast<std::size_t>(k)].y();
      t.center_u += 0.25 * t.corner_u[k];
      t.center_v += 0.25 * t.corner_v[k];
    }
    m.detections.push_back(t);
  }
  m.num_detections = static_cast<std::int32_t>(m.detections.size());
  return m;
}

CameraFeatures fromMessage(const asv::image_features_t& m) {
  checkLatency("image_features_t.latency_us", m.latency_us);
  if (m.camera != 1 && m.camera != 2) bad("image_features_t.camera", std::to_string(m.camera) + ", expected 1 or 2");
  if (m.width < 1 || m.width > kMaxImageSide || m.height < 1 || m.height > kMaxImageSide) {
    bad("image_features_t.width/height", std::to_string(m.width) + "x" + std::to_string(m.height) + ", expected 1..4096 px");
  }
  CameraFeatures f;
  f.camera = m.camera;
  f.frame = m.seq;
  f.width = m.width;
  f.height = m.height;
  for (std::size_t i = 0; i < m.detections.size(); ++i) {
    const asv::tag_detection_t& t = m.detections[i];
    const std::string where = "image_features_t.detections[" + std::to_string(i) + "]";
    if (t.id < 0) bad(where + ".id", std::to_string(t.id) + ", expected >= 0");
    TagDetection d;
    d.id = t.id;
    for (int k = 0; k < 4; ++k) {
      if (!std::isfinite(t.corner_u[k]) || !std::isfinite(t.corner_v[k])) bad(where + ".corner", "not a finite number");
      d.corners.emplace_back(t.corner_u[k], t.corner_v[k]);
    }
    f.detections.push_back(d);
  }
  return f;
}

asv::pose_t toMessage(const PoseMessage& p) {
  asv::pose_t m;
  m.utime = p.utime;
  m.seq = p.seq;
  m.latency_us = p.latency_us;
  m.parent_frame = p.parent;
  m.child_frame = p.child;
  m.valid = p.estimate.c1Mo ? 1 : 0;
  m.num_cameras = static_cast<std::int8_t>(p.estimate.cameras);
  const Pose pose = p.estimate.c1Mo ? *p.estimate.c1Mo : Pose();
  for (int i = 0; i < 3; ++i) m.position[i] = pose.t[i];
  m.orientation[0] = pose.q.w;
  m.orientation[1] = pose.q.x;
  m.orientation[2] = pose.q.y;
  m.orientation[3] = pose.q.z;
  return m;
}

PoseMessage fromMessage(const asv::pose_t& m) {
  PoseMessage p;
  checkLatency("pose_t.latency_us", m.latency_us);
  p.utime = m.utime;
  p.seq = m.seq;
  p.latency_us = m.latency_us;
  p.parent = m.parent_frame;
  p.child = m.child_frame;
  if (m.valid != 0 && m.valid != 1) bad("pose_t.valid", std::to_string(m.valid) + ", expected 0 or 1");
  if (m.num_cameras < 0 || m.num_cameras > 2 || (m.valid == 1 && m.num_cameras == 0)) {
    bad("pose_t.num_cameras", std::to_string(m.num_cameras) + ", expected 1 or 2 for a valid pose, 0..2 otherwise");
  }
  p.estimate.cameras = m.num_cameras;
  if (m.valid == 1) {
    Pose pose;
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(m.position[i])) bad("pose_t.position", "not a finite number");
      pose.t[i] = m.position[i];
    }
    const double n = std::sqrt(m.orientation[0] * m.orientation[0] + m.orientation[1] * m.orientation[1] +
                               m.orientation[2] * m.orientation[2] + m.orientation[3] * m.orientation[3]);
    if (!(std::abs(n - 1.0) < 1e-6)) bad("pose_t.orientation", "norm " + std::to_string(n) + ", expected a unit quaternion (w, x, y, z)");
    pose.q = Quaternion(m.orientation[0], m.orientation[1], m.orientation[2], m.orientation[3]).normalized();
    p.estimate.c1Mo = pose;
  } else {
    p.estimate.cameras = 0;
  }
  return p;
}

asv::servo_status_t toMessage(const ServoStatus& s) {
  const ServoController::Output& out = s.out;
  asv::servo_status_t m;
  m.utime = s.utime;
  m.seq = s.seq;
  m.pose_utime = s.pose_utime;
  m.pose_age_us = s.pose_age_us;
  m.state = static_cast<std::int8_t>(out.state);
  m.converged = out.converged ? 1 : 0;
  m.translation_error_m = out.estimated_translation_mm * 1e-3;
  m.rotation_error_rad = out.estimated_rotation_deg * kRadPerDeg;
  for (int i = 0; i < 6; ++i) m.camera_velocity[i] = out.v_c[i];
  m.iterations = s.iterations;
  m.stale_poses = s.stale_poses;
  m.decode_errors = s.decode_errors;
  m.lost_poses = s.lost_poses;
  m.lost_joint_states = s.lost_joint_states;
  return m;
}

void validate(const asv::servo_status_t& m) {
  if (m.state < 0 || m.state > static_cast<int>(ServoState::Predicting)) bad("servo_status_t.state", std::to_string(m.state) + ", expected 0..5");
  if (m.converged != 0 && m.converged != 1) bad("servo_status_t.converged", std::to_string(m.converged) + ", expected 0 or 1");
}

asv::target_state_t toMessage(const TargetStateMessage& s) {
  asv::target_state_t m;
  m.utime = s.utime;
  m.seq = s.seq;
  m.latency_us = s.latency_us;
  m.valid = s.valid ? 1 : 0;
  m.seen = s.seen ? 1 : 0;
  m.num_cameras = static_cast<std::int8_t>(s.cameras);
  const TargetFilter::State& x = s.state;
  for (int i = 0; i < 3; ++i) {
    m.position[i] = x.rMo.t[i];
    m.velocity[i] = x.v[i];
    m.angular_velocity[i] = x.w[i];
  }
  const Eigen::Vector4d q = x.rMo.q.wxyz();
  for (int i = 0; i < 4; ++i) m.orientation[i] = q[i];
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      m.position_covariance[6 * r + c] = x.P_position(r, c);
      m.rotation_covariance[6 * r + c] = x.P_rotation(r, c);
    }
  }
  return m;
}

TargetStateMessage fromMessage(const asv::target_state_t& m) {
  TargetStateMessage s;
  if (m.valid != 0 && m.valid != 1) bad("target_state_t.valid", std::to_string(m.valid) + ", expected 0 or 1");
  if (m.seen != 0 && m.seen != 1) bad("target_state_t.seen", std::to_string(m.seen) + ", expected 0 or 1");
  if (m.num_cameras < 0 || m.num_cameras > 2) bad("target_state_t.num_cameras", std::to_string(m.num_cameras) + ", expected 0, 1 or 2");
  if (m.seen && !m.valid) bad("target_state_t.seen", "1 with valid = 0");
  if (m.seen && m.num_cameras == 0) bad("target_state_t.num_cameras", "0 with seen = 1");
  checkLatency("target_state_t.latency_us", m.latency_us);
  s.utime = m.utime;
  s.seq = m.seq;
  s.latency_us = m.latency_us;
  s.valid = m.valid == 1;
  s.seen = m.seen == 1;
  s.cameras = m.num_cameras;
  if (!s.valid) return s;
  const auto finite = [](const double* a, int n, const char* field) {
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(a[i])) bad(std::string("target_state_t.") + field, "element " + std::to_string(i) + " is not finite");
    }
  };
  finite(m.position, 3, "position");
  finite(m.orientation, 4, "orientation");
  finite(m.velocity, 3, "velocity");
  finite(m.angular_velocity, 3, "angular_velocity");
  finite(m.position_covariance, 36, "position_covariance");
  finite(m.rotation_covariance, 36, "rotation_covariance");
  const double n = std::sqrt(m.orientation[0] * m.orientation[0] + m.orientation[1] * m.orientation[1] + m.orientation[2] * m.orientation[2] +
                             m.orientation[3] * m.orientation[3]);
  if (!(std::abs(n - 1.0) < 1e-6)) bad("target_state_t.orientation", "norm " + std::to_string(n) + ", expected a unit quaternion (w, x, y, z)");
  TargetFilter::State& x = s.state;
  x.t = static_cast<double>(m.utime) * 1e-6;
  x.rMo.q = Quaternion(m.orientation[0], m.orientation[1], m.orientation[2], m.orientation[3]).normalized();
  for (int i = 0; i < 3; ++i) {
    x.rMo.t[i] = m.position[i];
    x.v[i] = m.velocity[i];
    x.w[i] = m.angular_velocity[i];
  }
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      x.P_position(r, c) = m.position_covariance[6 * r + c];
      x.P_rotation(r, c) = m.rotation_covariance[6 * r + c];
    }
  }
  const auto covariance = [](const Eigen::Matrix<double, 6, 6>& P, const char* field) {
    const double scale = P.diagonal().cwiseAbs().maxCoeff();
    if (!(P.diagonal().minCoeff() > 0)) bad(std::string("target_state_t.") + field, "a diagonal element <= 0, expected a covariance");
    if (!((P - P.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * scale)) bad(std::string("target_state_t.") + field, "not symmetric");
  };
  covariance(x.P_position, "position_covariance");
  covariance(x.P_rotation, "rotation_covariance");
  return s;
}

asv::image_t toMessage(std::int64_t utime, std::int64_t seq, int camera, const vpImage<unsigned char>& image) {
  asv::image_t m;
  m.utime = utime;
  m.seq = seq;
  m.camera = static_cast<std::int8_t>(camera);
  m.width = static_cast<std::int32_t>(image.getWidth());
  m.height = static_cast<std::int32_t>(image.getHeight());
  m.row_stride = m.width;
  m.size = m.width * m.height;
  m.data.assign(image.bitmap, image.bitmap + m.size);
  return m;
}

vpImage<unsigned char> fromMessage(const asv::image_t& m) {
  if (m.camera != 1 && m.camera != 2) bad("image_t.camera", std::to_string(m.camera) + ", expected 1 or 2");
  if (m.width < 1 || m.width > kMaxImageSide || m.height < 1 || m.height > kMaxImageSide) {
    bad("image_t.width/height", std::to_string(m.width) + "x" + std::to_string(m.height) + ", expected 1..4096 px");
  }
  if (m.row_stride < m.width || static_cast<std::int64_t>(m.row_stride) * m.height != m.size) {
    bad("image_t.size", std::to_string(m.size) + " bytes for " + std::to_string(m.height) + " rows of stride " + std::to_string(m.row_stride));
  }
  vpImage<unsigned char> I(static_cast<unsigned>(m.height), static_cast<unsigned>(m.width));
  for (int r = 0; r < m.height; ++r) {
    std::memcpy(I[r], m.data.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(m.row_stride), static_cast<std::size_t>(m.width));
  }
  return I;
}

}  // namespace asv::msg
