// SPDX-License-Identifier: GPL-2.0-or-later
#include "calibration/active_rig.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "geometry/error.h"
#include "geometry/units.h"
#include "numerics/least_squares.h"

namespace asv {

Pose ActiveRigModel::eMc(int camera, const Eigen::VectorXd& reading_rad) const {
  if (camera != 1 && camera != 2) throw InputError("active rig: camera " + std::to_string(camera) + " (expected 1 or 2)");
  const auto k = static_cast<std::size_t>(camera - 1);
  const std::vector<ActiveRigJoint>& js = joints[k];
  if (reading_rad.size() == 0) return eMc_zero[k];
  if (static_cast<std::size_t>(reading_rad.size()) != js.size()) {
    throw InputError("active rig: camera " + std::to_string(camera) + " has " + std::to_string(js.size()) + " joints, got " +
                     std::to_string(reading_rad.size()) + " readings");
  }
  Pose m;
  for (std::size_t j = 0; j < js.size(); ++j) {
    m = m * Pose::screwDisplacement(js[j].axis_in_E, js[j].point_in_E, reading_rad[static_cast<Eigen::Index>(j)] - js[j].zero_offset_rad);
  }
  return m * eMc_zero[k];
}

namespace {

bool finitePose(const Pose& p) {
  return p.t.allFinite() && std::isfinite(p.q.w) && std::isfinite(p.q.x) && std::isfinite(p.q.y) && std::isfinite(p.q.z);
}

/// A pose perturbed on the left: exp(dθ) q, t + dt.
Pose perturbed(const Pose& p, const Eigen::Ref<const Eigen::VectorXd>& d) {
  Pose out;
  out.q = (Quaternion::fromRotationVector(d.head<3>()) * p.q).normalized();
  out.t = p.t + d.tail<3>();
  return out;
}

}  // namespace

ActiveRigRefinement refineActiveRig(const std::vector<ActiveRigView>& views, const ActiveRigModel& initial, const ActiveRigOptions& options) {
  // Check the views, and what each camera has.
  if (views.empty()) throw InputError("active rig: no views");
  std::size_t n_views[2] = {0, 0}, zero_views[2] = {0, 0};
  Eigen::VectorXd lo[2], hi[2];
  for (int c = 0; c < 2; ++c) {
    const auto nj = static_cast<Eigen::Index>(initial.joints[c].size());
    lo[c] = Eigen::VectorXd::Constant(nj, std::numeric_limits<double>::infinity());
    hi[c] = Eigen::VectorXd::Constant(nj, -std::numeric_limits<double>::infinity());
    if (!finitePose(initial.eMc_zero[c])) throw InputError("active rig: camera " + std::to_string(c + 1) + "'s initial eMc(0) is not finite");
    for (const ActiveRigJoint& j : initial.joints[c]) {
      if (!j.axis_in_E.allFinite() || j.axis_in_E.norm() < 1e-9 || !j.point_in_E.allFinite() || !std::isfinite(j.zero_offset_rad)) {
        throw InputError("active rig: camera " + std::to_string(c + 1) + " has an initial joint with a zero or non-finite axis, point or offset");
      }
    }
  }
  std::size_t points = 0;
  for (std::size_t v = 0; v < views.size(); ++v) {
    const ActiveRigView& w = views[v];
    const std::string at = "active rig: view " + std::to_string(v) + ": ";
    if (w.camera != 1 && w.camera != 2) throw InputError(at + "camera " + std::to_string(w.camera) + " (expected 1 or 2)");
    const int c = w.camera - 1;
    if (w.reading_rad.size() != 0 && static_cast<std::size_t>(w.reading_rad.size()) != initial.joints[c].size()) {
      throw InputError(at + std::to_string(w.reading_rad.size()) + " readings for camera " + std::to_string(w.camera) + "'s " +
                       std::to_string(initial.joints[c].size()) + " joints");
    }
    if (!w.reading_rad.allFinite()) throw InputError(at + "a reading is not finite");
    if (!finitePose(w.cMo)) throw InputError(at + "cMo is not finite");
    if (w.object.size() < 4 || w.object.size() != w.normalised.size()) {
      throw InputError(at + std::to_string(w.object.size()) + " target points and " + std::to_string(w.normalised.size()) +
                       " image points (expected the same count, at least 4)");
    }
    for (std::size_t i = 0; i < w.object.size(); ++i) {
      if (!w.object[i].allFinite() || !w.normalised[i].allFinite()) throw InputError(at + "point " + std::to_string(i) + " is not finite");
    }
    ++n_views[c];
    points += w.object.size();
    if (w.reading_rad.size() == 0) {
      ++zero_views[c];
    } else {
      lo[c] = lo[c].cwiseMin(w.reading_rad);
      hi[c] = hi[c].cwiseMax(w.reading_rad);
    }
  }
  for (int c = 0; c < 2; ++c) {
    if (initial.joints[c].empty() || n_views[c] == 0) continue;
    if (n_views[c] < 3) {
      throw DegenerateError("active rig: camera " + std::to_string(c + 1) + " has " + std::to_string(n_views[c]) + " views (at least 3)");
    }
    for (Eigen::Index j = 0; j < lo[c].size(); ++j) {
      const double span = hi[c][j] - lo[c][j];
      if (!(span >= 2.0 * kRadPerDeg)) {
        throw DegenerateError("active rig: camera " + std::to_string(c + 1) + " joint " + std::to_string(j + 1) + "'s readings span " +
                              (std::isfinite(span) ? std::to_string(span * kDegPerRad) + " deg" : std::string("nothing")) +
                              " over the views (at least 2 deg: its line cannot be seen)");
      }
    }
  }
  // The stations, and each one's start: eMo from its first view, through the initial model.
  ActiveRigRefinement out;
  out.views = views.size();
  out.points = points;
  std::vector<int> station_ids;
  std::vector<std::size_t> station_of(views.size());
  std::vector<Pose> eMo_start;
  for (std::size_t v = 0; v < views.size(); ++v) {
    const ActiveRigView& w = views[v];
    auto it = std::find(station_ids.begin(), station_ids.end(), w.station);
    if (it == station_ids.end()) {
      station_ids.push_back(w.station);
      eMo_start.push_back(initial.eMc(w.camera, w.reading_rad) * w.cMo);
      it = station_ids.end() - 1;
    }
    station_of[v] = static_cast<std::size_t>(it - station_ids.begin());
  }
  const auto stations = static_cast<Eigen::Index>(station_ids.size());
  // The parameters: [per station: eMo (6) | per camera with views: eMc(0) (6, camera 2's, if
  // asked and camera 1 has views), per joint: line (4), offset (1, if asked and observable)].
  struct JointBasis {
    Eigen::Vector3d f1, f2;
  };
  std::vector<JointBasis> basis[2];
  Eigen::Index at_camera[2] = {-1, -1};
  bool free_zero[2] = {false, false};
  Eigen::Index n = 6 * stations;
  for (int c = 0; c < 2; ++c) {
    if (n_views[c] == 0) continue;
    at_camera[c] = n;
    free_zero[c] = options.refine_camera2_zero && c == 1 && n_views[0] > 0;
    n += free_zero[c] ? 6 : 0;
    out.camera2_zero_refined = out.camera2_zero_refined || free_zero[c];
    out.offsets_refined[c] = options.refine_zero_offsets && zero_views[c] > 0 && zero_views[c] < n_views[c];
    for (const ActiveRigJoint& j : initial.joints[c]) {
      const Eigen::Vector3d u = j.axis_in_E.normalized();
      basis[c].push_back({u.unitOrthogonal(), u.cross(u.unitOrthogonal())});
      n += out.offsets_refined[c] ? 5 : 4;
    }
  }
  out.parameters = static_cast<int>(n);
  const auto model = [&](const Eigen::VectorXd& x) {
    ActiveRigModel m = initial;
    for (int c = 0; c < 2; ++c) {
      if (at_camera[c] < 0) continue;
      Eigen::Index at = at_camera[c];
      if (free_zero[c]) {
        m.eMc_zero[c] = perturbed(initial.eMc_zero[c], x.segment<6>(at));
        at += 6;
      }
      for (std::size_t j = 0; j < m.joints[c].size(); ++j) {
        const JointBasis& b = basis[c][j];
        ActiveRigJoint& jt = m.joints[c][j];
        jt.axis_in_E = (initial.joints[c][j].axis_in_E.normalized() + x[at] * b.f1 + x[at + 1] * b.f2).normalized();
        jt.point_in_E = initial.joints[c][j].point_in_E + x[at + 2] * b.f1 + x[at + 3] * b.f2;
        at += 4;
        if (out.offsets_refined[c]) jt.zero_offset_rad = initial.joints[c][j].zero_offset_rad + x[at++];
      }
    }
    return m;
  };
  const auto rows = static_cast<Eigen::Index>(2 * points);
  const auto project = [&](const Eigen::VectorXd& x, Eigen::VectorXd& r, const ActiveRigModel& m) {
    r.resize(rows);
    Eigen::Index row = 0;
    for (std::size_t v = 0; v < views.size(); ++v) {
      const ActiveRigView& w = views[v];
      const auto h = static_cast<Eigen::Index>(station_of[v]);
      const Pose cMo = m.eMc(w.camera, w.reading_rad).inverse() * perturbed(eMo_start[station_of[v]], x.segment<6>(6 * h));
      for (std::size_t i = 0; i < w.object.size(); ++i) {
        const Eigen::Vector3d P = cMo.act(w.object[i]);
        r.segment<2>(row) = P.head<2>() / P.z() - w.normalised[i];
        row += 2;
      }
    }
  };
  const ResidualFunction residuals = [&](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd*) { project(x, r, model(x)); };
  LmOptions o;
  o.max_iterations = 60;
  o.relative_tolerance = 1e-12;
  const LmResult lm = levenbergMarquardt(residuals, Eigen::VectorXd::Zero(n), false, o);
  out.model = model(lm.x);
  for (Eigen::Index h = 0; h < stations; ++h) {
    out.eMo.emplace_back(station_ids[static_cast<std::size_t>(h)], perturbed(eMo_start[static_cast<std::size_t>(h)], lm.x.segment<6>(6 * h)));
  }
  for (int c = 0; c < 2; ++c) {
    for (ActiveRigJoint& j : out.model.joints[c]) j.point_in_E -= j.point_in_E.dot(j.axis_in_E) * j.axis_in_E;  // nearest {E}'s origin
  }
  out.iterations = lm.iterations;
  out.converged = lm.converged;
  out.rms_before = std::sqrt(2 * lm.initial_cost / static_cast<double>(rows));
  out.rms_after = std::sqrt(2 * lm.final_cost / static_cast<double>(rows));
  Eigen::VectorXd r;
  project(lm.x, r, out.model);
  double sq[2] = {0, 0};
  std::size_t cnt[2] = {0, 0};
  Eigen::Index row = 0;
  for (const ActiveRigView& w : views) {
    const auto len = static_cast<Eigen::Index>(2 * w.object.size());
    sq[w.camera - 1] += r.segment(row, len).squaredNorm();
    cnt[w.camera - 1] += static_cast<std::size_t>(len);
    row += len;
  }
  for (int c = 0; c < 2; ++c) out.rms_after_camera[c] = cnt[c] ? std::sqrt(sq[c] / static_cast<double>(cnt[c])) : 0.0;
  if (!finitePose(out.model.eMc_zero[0]) || !finitePose(out.model.eMc_zero[1])) throw DegenerateError("active rig: the refinement is not finite");
  return out;
}

}  // namespace asv
