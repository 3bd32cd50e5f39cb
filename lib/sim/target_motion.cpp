// SPDX-License-Identifier: GPL-2.0-or-later
#include "sim/target_motion.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>

#include "geometry/units.h"

namespace asv {
namespace {
/// The centre after d seconds of one piecewise segment from (p, v).
void advance(const TargetMotion::Segment& seg, double d, Eigen::Vector3d& p, Eigen::Vector3d& v) {
  if (!seg.turn) {
    p += v * d + 0.5 * seg.acceleration_m_s2 * d * d;
    v += seg.acceleration_m_s2 * d;
    return;
  }
  const double w = seg.turn_rate_rad_s;
  if (std::abs(w) < 1e-12) {
    p += v * d;
    return;
  }
  const double c = std::cos(w * d), s = std::sin(w * d);
  p += Eigen::Vector3d((v.x() * s - v.y() * (1 - c)) / w, (v.x() * (1 - c) + v.y() * s) / w, v.z() * d);
  v = Eigen::Vector3d(c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z());
}

/// Stop-and-go: the distance covered along the direction and the speed, tau after the start.
void stopAndGo(const TargetMotion& m, double tau, double& s, double& v) {
  const double ta = m.speed_m_s / m.acceleration_m_s2, cycle = m.move_s + m.stop_s;
  const double per_cycle = m.speed_m_s * (m.move_s - ta);
  const double n = std::floor(tau / cycle), c = tau - n * cycle;
  if (c < ta) {
    s = 0.5 * m.acceleration_m_s2 * c * c;
    v = m.acceleration_m_s2 * c;
  } else if (c < m.move_s - ta) {
    s = 0.5 * m.acceleration_m_s2 * ta * ta + m.speed_m_s * (c - ta);
    v = m.speed_m_s;
  } else if (c < m.move_s) {
    const double d = m.move_s - c;
    s = per_cycle - 0.5 * m.acceleration_m_s2 * d * d;
    v = m.acceleration_m_s2 * d;
  } else {
    s = per_cycle;
    v = 0.0;
  }
  s += n * per_cycle;
}
}  // namespace

bool TargetMotion::moves() const {
  switch (type) {
    case Type::Static: return false;
    case Type::Linear: return velocity_m_s.norm() > 0 || angular_velocity_rad_s.norm() > 0;
    default: return true;
  }
}

void TargetMotion::centre(double tau, Eigen::Vector3d& offset, Eigen::Vector3d& velocity) const {
  offset.setZero();
  velocity.setZero();
  switch (type) {
    case Type::Static: return;
    case Type::Linear:
      offset = tau * velocity_m_s;
      velocity = velocity_m_s;
      return;
    case Type::Circle: {
      const double rate = 2.0 * M_PI / period_s, phase = rate * tau;
      offset = radius_m * Eigen::Vector3d(std::cos(phase) - 1.0, std::sin(phase), 0);
      velocity = radius_m * rate * Eigen::Vector3d(-std::sin(phase), std::cos(phase), 0);
      return;
    }
    case Type::Sine:
    case Type::Random:
      for (const Harmonic& h : harmonics) {
        offset[h.axis] += h.amplitude_m * (std::sin(h.omega_rad_s * tau + h.phase_rad) - std::sin(h.phase_rad));
        velocity[h.axis] += h.amplitude_m * h.omega_rad_s * std::cos(h.omega_rad_s * tau + h.phase_rad);
      }
      return;
    case Type::Piecewise: {
      velocity = velocity_m_s;
      double left = tau;
      for (const Segment& seg : segments) {
        const double d = std::min(left, seg.duration_s);
        advance(seg, d, offset, velocity);
        left -= d;
        if (left <= 0.0) return;
      }
      offset += velocity * left;  // after the last segment: at its last velocity
      return;
    }
    case Type::StopAndGo: {
      double s = 0, v = 0;
      stopAndGo(*this, tau, s, v);
      offset = s * direction;
      velocity = v * direction;
      return;
    }
  }
}

Pose TargetMotion::at(const Pose& rMo0, double t) const {
  const double tau = std::max(0.0, t - start_s);
  if (type == Type::Static || tau == 0.0) return rMo0;
  Pose p = rMo0;
  Eigen::Vector3d offset, velocity;
  centre(tau, offset, velocity);
  if (type == Type::Circle) {
    // (As written before the other types: the same figures to the bit.)
    const double phase = 2.0 * M_PI * tau / period_s;
    const Eigen::Vector3d c = rMo0.t - Eigen::Vector3d(radius_m, 0, 0);
    p.t = c + radius_m * Eigen::Vector3d(std::cos(phase), std::sin(phase), 0);
  } else {
    p.t = rMo0.t + offset;
  }
  if (type == Type::Linear || angular_velocity_rad_s.norm() > 0) {
    p.q = (Quaternion::fromRotationVector(tau * angular_velocity_rad_s) * rMo0.q).normalized();  // about the centre, axes of {R}
  }
  return p;
}

TargetMotion::Twist TargetMotion::twist(const Pose& /*rMo0*/, double t) const {
  Twist out;
  if (type == Type::Static || t < start_s) return out;
  Eigen::Vector3d offset;
  centre(t - start_s, offset, out.v);
  out.w = angular_velocity_rad_s;
  return out;
}

double TargetMotion::speed() const {
  switch (type) {
    case Type::Static: return 0.0;
    case Type::Linear: return velocity_m_s.norm();
    case Type::Circle: return 2.0 * M_PI * radius_m / period_s;
    default: break;
  }
  double top = 0.0;
  Eigen::Vector3d offset, v;
  for (int k = 0; k <= 20000; ++k) {
    centre(k * 0.005, offset, v);
    top = std::max(top, v.norm());
  }
  return top;
}

const char* toString(TargetMotion::Type t) {
  switch (t) {
    case TargetMotion::Type::Static: return "static";
    case TargetMotion::Type::Linear: return "linear";
    case TargetMotion::Type::Circle: return "circle";
    case TargetMotion::Type::Sine: return "sine";
    case TargetMotion::Type::Piecewise: return "piecewise";
    case TargetMotion::Type::StopAndGo: return "stop_and_go";
    case TargetMotion::Type::Random: return "random";
  }
  return "?";
}

std::vector<TargetMotion::Harmonic> randomHarmonics(std::uint64_t seed, const Eigen::Vector3d& axes, double max_speed_m_s,
                                                    double max_acceleration_m_s2, double bandwidth_hz, int per_axis) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<TargetMotion::Harmonic> out;
  Eigen::Vector3d speed = Eigen::Vector3d::Zero(), accel = Eigen::Vector3d::Zero();  // bounds per axis, before scaling
  for (int a = 0; a < 3; ++a) {
    if (axes[a] == 0.0) continue;
    for (int k = 0; k < per_axis; ++k) {
      TargetMotion::Harmonic h;
      h.axis = a;
      h.omega_rad_s = 2.0 * M_PI * bandwidth_hz * (0.1 + 0.9 * u(rng));
      // A phase of +-90 deg: every term starts at rest, so the path leaves the start without a jump in speed.
      h.phase_rad = u(rng) < 0.5 ? M_PI / 2 : -M_PI / 2;
      h.amplitude_m = std::abs(axes[a]) / h.omega_rad_s;  // each term the same speed before scaling
      speed[a] += h.amplitude_m * h.omega_rad_s;
      accel[a] += h.amplitude_m * h.omega_rad_s * h.omega_rad_s;
      out.push_back(h);
    }
  }
  // Every term at its peak at once bounds the speed and the acceleration: scaled to both limits.
  const double scale = std::min(max_speed_m_s / speed.norm(), max_acceleration_m_s2 / accel.norm());
  for (TargetMotion::Harmonic& h : out) h.amplitude_m *= scale;
  return out;
}

namespace {
/// A key of another type is named with the type it belongs to.
void onlyFor(const io::Field& f, const std::string& type) {
  static const std::map<std::string, std::vector<std::string>> keys = {
      {"linear", {"velocity_m_s"}},
      {"circle", {"radius_m", "period_s"}},
      {"sine", {"amplitude_m", "frequency_hz", "phase_deg"}},
      {"piecewise", {"segments", "velocity_m_s"}},
      {"stop_and_go", {"direction", "speed_m_s", "acceleration_m_s2", "move_s", "stop_s"}},
      {"random", {"seed", "max_speed_m_s", "max_acceleration_m_s2", "bandwidth_hz", "axes"}}};
  std::vector<std::string> allowed = {"type", "start_s"};
  if (type != "static") allowed.emplace_back("angular_velocity_deg_s");
  if (keys.count(type)) allowed.insert(allowed.end(), keys.at(type).begin(), keys.at(type).end());
  for (const auto& [owner, list] : keys) {
    for (const std::string& k : list) {
      if (f.has(k) && std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
        std::string why = "no '";
        why += k;
        why += "' for type ";
        why += type;
        why += " (it belongs to type ";
        why += owner;
        why += ")";
        f[k].fail(why);
      }
    }
  }
  if (type == "static" && f.has("angular_velocity_deg_s")) f["angular_velocity_deg_s"].fail("no angular velocity for a static target");
  f.allowOnly(allowed);
}

void readSine(const io::Field& f, TargetMotion& m) {
  const Eigen::Vector3d A = f["amplitude_m"].vector3(), hz = f["frequency_hz"].vector3();
  const Eigen::Vector3d phase = f.has("phase_deg") ? Eigen::Vector3d(f["phase_deg"].vector3() * kRadPerDeg) : Eigen::Vector3d::Zero();
  if (A.cwiseAbs().maxCoeff() > 10.0) f["amplitude_m"].fail("amplitudes within 10 m");
  if (hz.minCoeff() < 0.0 || hz.maxCoeff() > 100.0) f["frequency_hz"].fail("frequencies in [0, 100] Hz");
  for (int a = 0; a < 3; ++a) {
    if (A[a] != 0.0 && hz[a] > 0.0) m.harmonics.push_back({a, A[a], 2.0 * M_PI * hz[a], phase[a]});
  }
  if (m.harmonics.empty()) f["amplitude_m"].fail("a nonzero amplitude on an axis with a nonzero frequency");
}

void readPiecewise(const io::Field& f, TargetMotion& m) {
  if (f.has("velocity_m_s")) m.velocity_m_s = f["velocity_m_s"].vector3();
  if (m.velocity_m_s.norm() > 10.0) f["velocity_m_s"].fail("a speed below 10 m/s");
  const io::Field segs = f["segments"];
  if (segs.size() == 0) segs.fail("a non-empty list of segments");
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const io::Field s = segs[i];
    s.allowOnly({"duration_s", "acceleration_m_s2", "turn_rate_deg_s"});
    TargetMotion::Segment seg;
    seg.duration_s = s["duration_s"].number(1e-6, 1e6);
    if (s.has("acceleration_m_s2") == s.has("turn_rate_deg_s")) s.fail("a segment with either acceleration_m_s2 or turn_rate_deg_s");
    if (s.has("acceleration_m_s2")) {
      seg.acceleration_m_s2 = s["acceleration_m_s2"].vector3();
      if (seg.acceleration_m_s2.norm() > 100.0) s["acceleration_m_s2"].fail("an acceleration below 100 m/s^2");
    } else {
      seg.turn = true;
      seg.turn_rate_rad_s = s["turn_rate_deg_s"].number(-3600, 3600) * kRadPerDeg;
    }
    m.segments.push_back(seg);
  }
}

void readStopAndGo(const io::Field& f, TargetMotion& m) {
  const Eigen::Vector3d d = f["direction"].vector3();
  if (d.norm() < 1e-9) f["direction"].fail("a nonzero direction");
  m.direction = d.normalized();
  m.speed_m_s = f["speed_m_s"].number(1e-6, 10.0);
  m.acceleration_m_s2 = f["acceleration_m_s2"].number(1e-6, 100.0);
  m.move_s = f["move_s"].number(1e-6, 1e6);
  m.stop_s = f.has("stop_s") ? f["stop_s"].number(0.0, 1e6) : 0.0;
  if (m.move_s < 2.0 * m.speed_m_s / m.acceleration_m_s2) {
    f["move_s"].fail("at least 2 speed_m_s / acceleration_m_s2 = " + std::to_string(2.0 * m.speed_m_s / m.acceleration_m_s2) +
                     " s (the time to reach the speed and to stop again)");
  }
}

void readRandom(const io::Field& f, TargetMotion& m) {
  const auto seed = static_cast<std::uint64_t>(f["seed"].number(0, 9.007199254740992e15));
  const double v = f["max_speed_m_s"].number(1e-6, 10.0), a = f["max_acceleration_m_s2"].number(1e-6, 100.0);
  const double bw = f["bandwidth_hz"].number(1e-3, 50.0);
  const Eigen::Vector3d axes = f.has("axes") ? f["axes"].vector3() : Eigen::Vector3d(1, 1, 0);
  if (axes.cwiseAbs().maxCoeff() == 0.0 || axes.cwiseAbs().maxCoeff() > 1.0) f["axes"].fail("weights in [-1, 1], one of them nonzero");
  m.harmonics = randomHarmonics(seed, axes, v, a, bw);
}
}  // namespace

TargetMotion readTargetMotion(const io::Field& f) {
  TargetMotion m;
  const std::string type = f.has("type") ? f["type"].text() : "static";
  static const std::map<std::string, TargetMotion::Type> types = {
      {"static", TargetMotion::Type::Static},       {"linear", TargetMotion::Type::Linear}, {"circle", TargetMotion::Type::Circle},
      {"sine", TargetMotion::Type::Sine},           {"piecewise", TargetMotion::Type::Piecewise},
      {"stop_and_go", TargetMotion::Type::StopAndGo}, {"random", TargetMotion::Type::Random}};
  if (!types.count(type)) f["type"].fail("static, linear, circle, sine, piecewise, stop_and_go or random");
  m.type = types.at(type);
  onlyFor(f, type);
  if (f.has("start_s")) m.start_s = f["start_s"].number(0, 1e6);
  if (f.has("angular_velocity_deg_s")) m.angular_velocity_rad_s = f["angular_velocity_deg_s"].vector3() * kRadPerDeg;
  if (m.angular_velocity_rad_s.norm() > 10.0 * M_PI) f["angular_velocity_deg_s"].fail("an angular speed below 1800 deg/s");
  switch (m.type) {
    case TargetMotion::Type::Linear:
      if (f.has("velocity_m_s")) m.velocity_m_s = f["velocity_m_s"].vector3();
      if (m.velocity_m_s.norm() > 10.0) f["velocity_m_s"].fail("a speed below 10 m/s");
      break;
    case TargetMotion::Type::Circle:
      m.radius_m = f["radius_m"].number();
      if (!(m.radius_m > 0) || m.radius_m > 100) f["radius_m"].fail("a radius in (0, 100] m");
      m.period_s = f["period_s"].number();
      if (!(m.period_s > 0) || m.period_s > 1e6) f["period_s"].fail("a period in (0, 1e6] s");
      break;
    case TargetMotion::Type::Sine: readSine(f, m); break;
    case TargetMotion::Type::Piecewise: readPiecewise(f, m); break;
    case TargetMotion::Type::StopAndGo: readStopAndGo(f, m); break;
    case TargetMotion::Type::Random: readRandom(f, m); break;
    case TargetMotion::Type::Static: break;
  }
  return m;
}

}  // namespace asv
