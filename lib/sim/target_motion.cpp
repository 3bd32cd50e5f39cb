// SPDX-License-Identifier: GPL-2.0-or-later
#include "sim/target_motion.h"

#include <cmath>

#include "geometry/units.h"

namespace asv {

bool TargetMotion::moves() const {
  switch (type) {
    case Type::Static: return false;
    case Type::Linear: return velocity_m_s.norm() > 0 || angular_velocity_rad_s.norm() > 0;
    case Type::Circle: return true;
  }
  return false;
}

Pose TargetMotion::at(const Pose& rMo0, double t) const {
  const double tau = std::max(0.0, t - start_s);
  if (type == Type::Static || tau == 0.0) return rMo0;
  Pose p = rMo0;
  if (type == Type::Linear) {
    p.t = rMo0.t + tau * velocity_m_s;
    p.q = (Quaternion::fromRotationVector(tau * angular_velocity_rad_s) * rMo0.q).normalized();  // about the centre, axes of {R}
  } else {
    const double phase = 2.0 * M_PI * tau / period_s;
    const Eigen::Vector3d centre = rMo0.t - Eigen::Vector3d(radius_m, 0, 0);
    p.t = centre + radius_m * Eigen::Vector3d(std::cos(phase), std::sin(phase), 0);
  }
  return p;
}

TargetMotion::Twist TargetMotion::twist(const Pose& /*rMo0*/, double t) const {
  Twist out;
  if (type == Type::Static || t < start_s) return out;
  if (type == Type::Linear) {
    out.v = velocity_m_s;
    out.w = angular_velocity_rad_s;
  } else {
    const double rate = 2.0 * M_PI / period_s, phase = rate * (t - start_s);
    out.v = radius_m * rate * Eigen::Vector3d(-std::sin(phase), std::cos(phase), 0);
  }
  return out;
}

double TargetMotion::speed() const {
  switch (type) {
    case Type::Static: return 0.0;
    case Type::Linear: return velocity_m_s.norm();
    case Type::Circle: return 2.0 * M_PI * radius_m / period_s;
  }
  return 0.0;
}

const char* toString(TargetMotion::Type t) {
  switch (t) {
    case TargetMotion::Type::Static: return "static";
    case TargetMotion::Type::Linear: return "linear";
    case TargetMotion::Type::Circle: return "circle";
  }
  return "?";
}

TargetMotion readTargetMotion(const io::Field& f) {
  f.allowOnly({"type", "start_s", "velocity_m_s", "angular_velocity_deg_s", "radius_m", "period_s"});
  TargetMotion m;
  const std::string type = f.has("type") ? f["type"].text() : "static";
  if (type == "static") m.type = TargetMotion::Type::Static;
  else if (type == "linear") m.type = TargetMotion::Type::Linear;
  else if (type == "circle") m.type = TargetMotion::Type::Circle;
  else f["type"].fail("static, linear or circle");
  const auto only = [&](const char* key, const char* for_type) {
    if (f.has(key)) f[key].fail(std::string("no '") + key + "' for type " + type + " (it belongs to type " + for_type + ")");
  };
  if (f.has("start_s")) m.start_s = f["start_s"].number(0, 1e6);
  if (m.type == TargetMotion::Type::Linear) {
    only("radius_m", "circle");
    only("period_s", "circle");
    if (f.has("velocity_m_s")) m.velocity_m_s = f["velocity_m_s"].vector3();
    if (f.has("angular_velocity_deg_s")) m.angular_velocity_rad_s = f["angular_velocity_deg_s"].vector3() * kRadPerDeg;
    if (m.velocity_m_s.norm() > 10.0) f["velocity_m_s"].fail("a speed below 10 m/s");
    if (m.angular_velocity_rad_s.norm() > 10.0 * M_PI) f["angular_velocity_deg_s"].fail("an angular speed below 1800 deg/s");
  } else if (m.type == TargetMotion::Type::Circle) {
    only("velocity_m_s", "linear");
    only("angular_velocity_deg_s", "linear");
    m.radius_m = f["radius_m"].number();
    if (!(m.radius_m > 0) || m.radius_m > 100) f["radius_m"].fail("a radius in (0, 100] m");
    m.period_s = f["period_s"].number();
    if (!(m.period_s > 0) || m.period_s > 1e6) f["period_s"].fail("a period in (0, 1e6] s");
  } else {
    for (const char* k : {"velocity_m_s", "angular_velocity_deg_s", "radius_m", "period_s"}) only(k, "linear or circle");
  }
  return m;
}

}  // namespace asv
