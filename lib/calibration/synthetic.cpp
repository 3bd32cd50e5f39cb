// SPDX-License-Identifier: GPL-2.0-or-later
#include "calibration/synthetic.h"

#include <cmath>
#include <random>

#include "geometry/error.h"
#include "geometry/units.h"

namespace asv {
namespace {

Pose perturb(const Pose& p, std::mt19937_64& rng, double sr, double st) {
  std::normal_distribution<double> nr(0.0, sr > 0 ? sr : 1.0), nt(0.0, st > 0 ? st : 1.0);
  const Eigen::Vector3d w = sr > 0 ? Eigen::Vector3d(nr(rng), nr(rng), nr(rng)) : Eigen::Vector3d::Zero();
  const Eigen::Vector3d d = st > 0 ? Eigen::Vector3d(nt(rng), nt(rng), nt(rng)) : Eigen::Vector3d::Zero();
  return {(p.q * Quaternion::fromRotationVector(w)).normalized(), p.t + d};
}

/// Camera pose oMc looking at the target origin from `eye` (in {o}), with roll `roll` about its axis.
Pose lookAt(const Eigen::Vector3d& eye, double roll) {
  const Eigen::Vector3d z = (-eye).normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitX().cross(z);
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY().cross(z);
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  const Quaternion q = Quaternion::fromRotationMatrix(R) * Quaternion::fromAxisAngle(Eigen::Vector3d::UnitZ(), roll);
  return {q.normalized(), eye};
}
}  // namespace

Pose syntheticEMc(double angle_deg) {
  return {Quaternion::fromAxisAngle(Eigen::Vector3d(0.3, -0.5, 0.81), angle_deg * kRadPerDeg), Eigen::Vector3d(0.05, -0.03, 0.1)};
}

SyntheticHandEyeOptions defaultSyntheticOptions() {
  SyntheticHandEyeOptions o;
  o.eMc = syntheticEMc(5.0);
  // Target 0.6 m in front of the base on the floor side, z_o up.
  o.rMo = Pose(Quaternion::fromAxisAngle(Eigen::Vector3d::UnitZ(), 0.3), Eigen::Vector3d(0.6, 0.1, -0.2));
  return o;
}

SyntheticHandEye makeSyntheticHandEye(const SyntheticHandEyeOptions& o) {
  if (o.views < 3) throw InputError("synthetic hand-eye: at least 3 views, got " + std::to_string(o.views));
  if (!(o.rotation_noise_deg >= 0) || !(o.translation_noise_mm >= 0)) throw InputError("synthetic hand-eye: noise must be >= 0");
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  SyntheticHandEye out;
  out.eMc = o.eMc;
  out.rMo = o.rMo;
  const Pose cMe = o.eMc.inverse();
  Pose previous;
  bool have_previous = false;
  int attempts = 0;
  while (static_cast<int>(out.rMe_true.size()) < o.views) {
    if (++attempts > 100000) throw InputError("synthetic hand-eye: cannot place view " + std::to_string(out.rMe_true.size()) + " with the requested spacing");
    // Hemisphere above the target: polar angle 0-60 deg, distance 0.4-0.6 m, roll +-90 deg.
    const double polar = 60.0 * kRadPerDeg * std::sqrt(u(rng)), azimuth = 2 * M_PI * u(rng), dist = 0.4 + 0.2 * u(rng);
    const Eigen::Vector3d eye(dist * std::sin(polar) * std::cos(azimuth), dist * std::sin(polar) * std::sin(azimuth),
                              dist * std::cos(polar));
    const Pose oMc = lookAt(eye, (u(rng) - 0.5) * M_PI);
    if (have_previous) {
      const double rel = angularDistance(previous.q, oMc.q) * kDegPerRad;
      if (rel < 10.0 || rel > 40.0) continue;
    }
    previous = oMc;
    have_previous = true;
    attempts = 0;  // a budget per view
    const Pose cMo = oMc.inverse();
    const Pose rMe = o.rMo * oMc * cMe;
    out.rMe_true.push_back(rMe);
    out.cMo_true.push_back(cMo);
    out.rMe.push_back(perturb(rMe, rng, o.rotation_noise_deg * kRadPerDeg, o.translation_noise_mm * 1e-3));
    out.cMo.push_back(perturb(cMo, rng, o.rotation_noise_deg * kRadPerDeg, o.translation_noise_mm * 1e-3));
  }
  return out;
}

}  // namespace asv
