// SPDX-License-Identifier: GPL-2.0-or-later
#include "calibration/joint_axis.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "geometry/error.h"
#include "geometry/units.h"
#include "numerics/least_squares.h"

namespace asv {

namespace {

/// The closed form on the views of one station: the line in the reference camera's frame {C0}
/// (u_c0, p_c0) and the fit's diagnostics.
JointAxisFit closedForm(const std::vector<JointView>& views, std::size_t reference, Eigen::Vector3d& u_c0, Eigen::Vector3d& p_c0) {
  const std::size_t n = views.size();
  if (n < 3) throw InputError("joint axis: at least 3 views of the reference's station, got " + std::to_string(n));
  // The relative motions in the target's frame: G_k = oMc_k oMc_ref^-1 = exp(xi_o d_k).
  const Pose oMc_ref = views[reference].cMo.inverse();
  std::vector<Pose> G(n);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  double widest = 0;
  for (std::size_t k = 0; k < n; ++k) {
    G[k] = views[k].cMo.inverse() * oMc_ref.inverse();
    if (G[k].q.w < 0) G[k].q = Quaternion(-G[k].q.w, -G[k].q.x, -G[k].q.y, -G[k].q.z);
    const Eigen::Vector3d v(G[k].q.x, G[k].q.y, G[k].q.z);
    scatter += v * v.transpose();
    widest = std::max(widest, 2 * std::atan2(v.norm(), G[k].q.w));
  }
  if (widest < 2 * kRadPerDeg) {
    throw DegenerateError("joint axis: the views turn the camera by at most " + std::to_string(widest * kDegPerRad) +
                          " deg; at least 2 deg are needed to see an axis");
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  Eigen::Vector3d u = eig.eigenvectors().col(2).normalized();
  // Orientation: a positive reading change turns positively about u.
  double s = 0;
  for (std::size_t k = 0; k < n; ++k) s += u.dot(Eigen::Vector3d(G[k].q.x, G[k].q.y, G[k].q.z)) * (views[k].reading_rad - views[reference].reading_rad);
  if (s < 0) u = -u;

  JointAxisFit out;
  out.views = static_cast<int>(n);
  std::vector<double> angle(n);
  double axis_sq = 0;
  int axis_n = 0;
  double sxy = 0, sxx = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d v(G[k].q.x, G[k].q.y, G[k].q.z);
    angle[k] = 2 * std::atan2(u.dot(v), G[k].q.w);
    if (v.norm() > std::sin(0.25 * kRadPerDeg)) {  // the direction of a rotation under 0.5 deg says little
      const double off = std::asin(std::min(1.0, (v - u.dot(v) * u).norm() / v.norm()));
      axis_sq += off * off;
      ++axis_n;
    }
    const double dr = views[k].reading_rad - views[reference].reading_rad;
    sxy += angle[k] * dr;
    sxx += dr * dr;
  }
  out.axis_rms_rad = axis_n ? std::sqrt(axis_sq / axis_n) : 0.0;
  if (out.axis_rms_rad > 5 * kRadPerDeg) {
    throw DegenerateError("joint axis: the rotations' axes scatter by " + std::to_string(out.axis_rms_rad * kDegPerRad) +
                          " deg RMS about their mean: not the motion of one revolute joint");
  }
  out.gain = sxx > 0 ? sxy / sxx : 1.0;
  // The offset: each view's reading minus its angle from the kinematic zero, averaged.
  double offset = 0;
  for (std::size_t k = 0; k < n; ++k) offset += views[k].reading_rad - angle[k];
  out.zero_offset_rad = offset / static_cast<double>(n);
  double angle_sq = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double r = angle[k] - (views[k].reading_rad - out.zero_offset_rad);
    angle_sq += r * r;
  }
  out.angle_rms_rad = std::sqrt(angle_sq / static_cast<double>(n));

  // The line's point: (I - R_k) p = t_k for every view, pinned along u to the reference camera's centre.
  const Eigen::Vector3d c_ref = oMc_ref.t;
  Eigen::Matrix3d A = u * u.transpose();
  Eigen::Vector3d b = u * u.dot(c_ref);
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Matrix3d M = Eigen::Matrix3d::Identity() - G[k].rotation();
    A += M.transpose() * M;
    b += M.transpose() * G[k].t;
  }
  const Eigen::Vector3d p = A.ldlt().solve(b);
  double t_sq = 0;
  for (std::size_t k = 0; k < n; ++k) t_sq += (G[k].t - (Eigen::Matrix3d::Identity() - G[k].rotation()) * p).squaredNorm();
  out.translation_rms_m = std::sqrt(t_sq / static_cast<double>(n));

  u_c0 = views[reference].cMo.q.rotate(u).normalized();
  p_c0 = views[reference].cMo.act(p);
  return out;
}

/// Levenberg-Marquardt on the reprojection error of every view: the line in {C0} and, per station,
/// the target's pose in the zero camera. Each view's angle is its reading less the reference's: with
/// free angles a monocular view cannot tell a turn about a line behind the camera from a slightly
/// larger turn about its centre (both shift the image alike), so the lever arm would be lost; the
/// encoders resolve it.
void refine(const std::vector<JointView>& views, std::size_t reference, Eigen::Vector3d& u_c0, Eigen::Vector3d& p_c0, JointAxisFit& out) {
  const std::size_t n = views.size();
  const double r0 = views[reference].reading_rad;
  const auto zeroCamera = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& p, double th) {
    const Quaternion q = Quaternion::fromAxisAngle(u, th);
    return Pose(q, p - q.rotate(p));  // c0Mck: the camera after turning th about the line
  };
  // The stations, and each one's start: c0Mo from its view nearest the zero, through the line.
  std::vector<int> station_ids;
  std::vector<std::size_t> station_of(n);
  std::vector<Pose> start;
  for (std::size_t k = 0; k < n; ++k) {
    auto it = std::find(station_ids.begin(), station_ids.end(), views[k].station);
    if (it == station_ids.end()) {
      station_ids.push_back(views[k].station);
      start.push_back(zeroCamera(u_c0, p_c0, views[k].reading_rad - r0) * views[k].cMo);
      it = station_ids.end() - 1;
    }
    station_of[k] = static_cast<std::size_t>(it - station_ids.begin());
  }
  const auto H = static_cast<Eigen::Index>(station_ids.size());
  const Eigen::Vector3d f1 = u_c0.unitOrthogonal(), f2 = u_c0.cross(f1);
  const Eigen::Vector3d u_start = u_c0, p_start = p_c0;
  Eigen::Index rows = 0;
  for (const JointView& v : views) rows += 2 * static_cast<Eigen::Index>(v.object.size());
  // x = [direction (2) | point (2) | per station: c0Mo rotation (3, about its start), translation (3)].
  const auto line = [&](const Eigen::VectorXd& x, Eigen::Vector3d& u, Eigen::Vector3d& p) {
    u = (u_start + x[0] * f1 + x[1] * f2).normalized();
    p = p_start + x[2] * f1 + x[3] * f2;
  };
  const auto c0Mo = [&](const Eigen::VectorXd& x, std::size_t h) {
    const Eigen::Index at = 4 + 6 * static_cast<Eigen::Index>(h);
    return Pose((Quaternion::fromRotationVector(x.segment<3>(at)) * start[h].q).normalized(), start[h].t + x.segment<3>(at + 3));
  };
  const ResidualFunction residuals = [&](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd*) {
    Eigen::Vector3d u, p;
    line(x, u, p);
    r.resize(rows);
    Eigen::Index row = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const JointView& v = views[k];
      const Pose ckMo = zeroCamera(u, p, v.reading_rad - r0).inverse() * c0Mo(x, station_of[k]);
      for (std::size_t i = 0; i < v.object.size(); ++i) {
        const Eigen::Vector3d P = ckMo.act(v.object[i]);
        r.segment<2>(row) = P.head<2>() / P.z() - v.normalised[i];
        row += 2;
      }
    }
  };
  LmOptions lo;
  lo.max_iterations = 50;
  const LmResult lm = levenbergMarquardt(residuals, Eigen::VectorXd::Zero(4 + 6 * H), false, lo);
  Eigen::Vector3d u, p;
  line(lm.x, u, p);
  u_c0 = u;
  p_c0 = p - p.dot(u) * u;  // the line's point nearest the zero camera's centre (the origin of {C0})
  // The reference view is the kinematic zero: its reading is the offset.
  out.zero_offset_rad = r0;
  out.refined = true;
  out.stations = static_cast<int>(H);
  out.reprojection_rms = std::sqrt(2 * lm.final_cost / static_cast<double>(rows));
}

}  // namespace

JointAxisFit fitJointAxis(const std::vector<JointView>& views, std::size_t reference, const Pose& eMc_zero) {
  const std::size_t n = views.size();
  if (n < 3) throw InputError("joint axis: at least 3 views, got " + std::to_string(n));
  if (reference >= n) throw InputError("joint axis: reference view " + std::to_string(reference) + " of " + std::to_string(n));
  for (std::size_t k = 0; k < n; ++k) {
    const JointView& v = views[k];
    if (!std::isfinite(v.reading_rad) || !v.cMo.t.allFinite() || !std::isfinite(v.cMo.q.w) || !std::isfinite(v.cMo.q.x) ||
        !std::isfinite(v.cMo.q.y) || !std::isfinite(v.cMo.q.z)) {
      throw InputError("joint axis: view " + std::to_string(k) + " has a non-finite reading or pose");
    }
  }
  // The closed form on the reference's station.
  std::vector<JointView> own;
  std::size_t own_reference = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (views[k].station != views[reference].station) continue;
    if (k == reference) own_reference = own.size();
    own.push_back(views[k]);
  }
  Eigen::Vector3d u_c0, p_c0;
  JointAxisFit out = closedForm(own, own_reference, u_c0, p_c0);
  out.views = static_cast<int>(n);
  const bool with_points = std::all_of(views.begin(), views.end(), [](const JointView& v) {
    return v.object.size() >= 4 && v.object.size() == v.normalised.size();
  });
  if (with_points) refine(views, reference, u_c0, p_c0, out);
  // Into the hand frame: {C0} is the camera at the kinematic zero, eMc_zero.
  out.axis_in_E = eMc_zero.q.rotate(u_c0).normalized();
  out.point_in_E = eMc_zero.act(p_c0);
  if (!out.axis_in_E.allFinite() || !out.point_in_E.allFinite()) throw DegenerateError("joint axis: the fit is not finite");
  return out;
}

LineError lineError(const Eigen::Vector3d& axis, const Eigen::Vector3d& point, const Eigen::Vector3d& true_axis, const Eigen::Vector3d& true_point) {
  const Eigen::Vector3d a = axis.normalized(), b = true_axis.normalized();
  LineError e;
  e.direction_rad = std::atan2(a.cross(b).norm(), std::abs(a.dot(b)));
  const Eigen::Vector3d d = true_point - point;
  e.point_m = (d - d.dot(a) * a).norm();
  return e;
}

}  // namespace asv
