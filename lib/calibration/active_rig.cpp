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

namespace {

/// What the views give each camera: their count, those at zero readings, each joint's reading range.
struct ViewCounts {
  std::size_t views[2] = {0, 0}, zero_views[2] = {0, 0}, points = 0;
  Eigen::VectorXd lo[2], hi[2];
};

void checkInitial(const ActiveRigModel& initial) {
  for (int c = 0; c < 2; ++c) {
    if (!finitePose(initial.eMc_zero[c])) throw InputError("active rig: camera " + std::to_string(c + 1) + "'s initial eMc(0) is not finite");
    for (const ActiveRigJoint& j : initial.joints[c]) {
      if (!j.axis_in_E.allFinite() || j.axis_in_E.norm() < 1e-9 || !j.point_in_E.allFinite() || !std::isfinite(j.zero_offset_rad)) {
        throw InputError("active rig: camera " + std::to_string(c + 1) + " has an initial joint with a zero or non-finite axis, point or offset");
      }
    }
  }
}

void checkView(const ActiveRigView& w, std::size_t v, const ActiveRigModel& initial) {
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
}

/// The views checked and counted; a camera with joints and views needs 3 views and each joint's
/// readings spread over 2 degrees (else its line cannot be seen).
ViewCounts countViews(const std::vector<ActiveRigView>& views, const ActiveRigModel& initial) {
  if (views.empty()) throw InputError("active rig: no views");
  checkInitial(initial);
  ViewCounts n;
  for (int c = 0; c < 2; ++c) {
    const auto nj = static_cast<Eigen::Index>(initial.joints[c].size());
    n.lo[c] = Eigen::VectorXd::Constant(nj, std::numeric_limits<double>::infinity());
    n.hi[c] = Eigen::VectorXd::Constant(nj, -std::numeric_limits<double>::infinity());
  }
  for (std::size_t v = 0; v < views.size(); ++v) {
    const ActiveRigView& w = views[v];
    checkView(w, v, initial);
    const int c = w.camera - 1;
    ++n.views[c];
    n.points += w.object.size();
    if (w.reading_rad.size() == 0) {
      ++n.zero_views[c];
    } else {
      n.lo[c] = n.lo[c].cwiseMin(w.reading_rad);
      n.hi[c] = n.hi[c].cwiseMax(w.reading_rad);
    }
  }
  for (int c = 0; c < 2; ++c) {
    if (initial.joints[c].empty() || n.views[c] == 0) continue;
    if (n.views[c] < 3) throw DegenerateError("active rig: camera " + std::to_string(c + 1) + " has " + std::to_string(n.views[c]) + " views (at least 3)");
    for (Eigen::Index j = 0; j < n.lo[c].size(); ++j) {
      const double span = n.hi[c][j] - n.lo[c][j];
      if (!(span >= 2.0 * kRadPerDeg)) {
        throw DegenerateError("active rig: camera " + std::to_string(c + 1) + " joint " + std::to_string(j + 1) + "'s readings span " +
                              (std::isfinite(span) ? std::to_string(span * kDegPerRad) + " deg" : std::string("nothing")) +
                              " over the views (at least 2 deg: its line cannot be seen)");
      }
    }
  }
  return n;
}

/// The stations (target placements), and each one's start: eMo from its first view, through the initial model.
struct Stations {
  std::vector<int> ids;
  std::vector<std::size_t> of;  // per view
  std::vector<Pose> eMo_start;
};

Stations stationsOf(const std::vector<ActiveRigView>& views, const ActiveRigModel& initial) {
  Stations st;
  st.of.resize(views.size());
  for (std::size_t v = 0; v < views.size(); ++v) {
    const ActiveRigView& w = views[v];
    auto it = std::find(st.ids.begin(), st.ids.end(), w.station);
    if (it == st.ids.end()) {
      st.ids.push_back(w.station);
      st.eMo_start.push_back(initial.eMc(w.camera, w.reading_rad) * w.cMo);
      it = st.ids.end() - 1;
    }
    st.of[v] = static_cast<std::size_t>(it - st.ids.begin());
  }
  return st;
}

/// The parameters: [per station: eMo (6) | per camera with views: eMc(0) (6, camera 2's, if asked
/// and camera 1 has views), per joint: line (4: its axis and point moved in the plane normal to
/// the axis), offset (1, if asked and observable)].
struct Layout {
  struct JointBasis {
    Eigen::Vector3d f1, f2;
  };
  std::vector<JointBasis> basis[2];
  Eigen::Index at_camera[2] = {-1, -1};
  bool free_zero[2] = {false, false}, offsets[2] = {false, false};
  Eigen::Index n = 0;

  Layout(const ActiveRigModel& initial, const ViewCounts& views, Eigen::Index stations, const ActiveRigOptions& options) : n(6 * stations) {
    for (int c = 0; c < 2; ++c) {
      if (views.views[c] == 0) continue;
      at_camera[c] = n;
      free_zero[c] = options.refine_camera2_zero && c == 1 && views.views[0] > 0;
      n += free_zero[c] ? 6 : 0;
      offsets[c] = options.refine_zero_offsets && views.zero_views[c] > 0 && views.zero_views[c] < views.views[c];
      for (const ActiveRigJoint& j : initial.joints[c]) {
        const Eigen::Vector3d u = j.axis_in_E.normalized();
        basis[c].push_back({u.unitOrthogonal(), u.cross(u.unitOrthogonal())});
        n += offsets[c] ? 5 : 4;
      }
    }
  }

  ActiveRigModel model(const ActiveRigModel& initial, const Eigen::VectorXd& x) const {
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
        if (offsets[c]) jt.zero_offset_rad = initial.joints[c][j].zero_offset_rad + x[at++];
      }
    }
    return m;
  }
};

/// Every view's points reprojected through the model and the stations' eMo (normalised image coordinates).
void reprojection(const std::vector<ActiveRigView>& views, const Stations& st, const Eigen::VectorXd& x, const ActiveRigModel& m, Eigen::Index rows,
                  Eigen::VectorXd& r) {
  r.resize(rows);
  Eigen::Index row = 0;
  for (std::size_t v = 0; v < views.size(); ++v) {
    const ActiveRigView& w = views[v];
    const auto h = static_cast<Eigen::Index>(st.of[v]);
    const Pose cMo = m.eMc(w.camera, w.reading_rad).inverse() * perturbed(st.eMo_start[st.of[v]], x.segment<6>(6 * h));
    for (std::size_t i = 0; i < w.object.size(); ++i) {
      const Eigen::Vector3d P = cMo.act(w.object[i]);
      r.segment<2>(row) = P.head<2>() / P.z() - w.normalised[i];
      row += 2;
    }
  }
}

/// Each camera's RMS of the residuals r (view after view).
void perCameraRms(const std::vector<ActiveRigView>& views, const Eigen::VectorXd& r, double (&rms)[2]) {
  double sq[2] = {0, 0};
  std::size_t cnt[2] = {0, 0};
  Eigen::Index row = 0;
  for (const ActiveRigView& w : views) {
    const auto len = static_cast<Eigen::Index>(2 * w.object.size());
    sq[w.camera - 1] += r.segment(row, len).squaredNorm();
    cnt[w.camera - 1] += static_cast<std::size_t>(len);
    row += len;
  }
  for (int c = 0; c < 2; ++c) rms[c] = cnt[c] ? std::sqrt(sq[c] / static_cast<double>(cnt[c])) : 0.0;
}

}  // namespace

ActiveRigRefinement refineActiveRig(const std::vector<ActiveRigView>& views, const ActiveRigModel& initial, const ActiveRigOptions& options) {
  const ViewCounts counts = countViews(views, initial);
  const Stations st = stationsOf(views, initial);
  const auto stations = static_cast<Eigen::Index>(st.ids.size());
  const Layout layout(initial, counts, stations, options);
  ActiveRigRefinement out;
  out.views = views.size();
  out.points = counts.points;
  out.parameters = static_cast<int>(layout.n);
  out.camera2_zero_refined = layout.free_zero[0] || layout.free_zero[1];
  for (int c = 0; c < 2; ++c) out.offsets_refined[c] = layout.offsets[c];
  const auto rows = static_cast<Eigen::Index>(2 * counts.points);
  const ResidualFunction residuals = [&](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd*) {
    reprojection(views, st, x, layout.model(initial, x), rows, r);
  };
  LmOptions o;
  o.max_iterations = 60;
  o.relative_tolerance = 1e-12;
  const LmResult lm = levenbergMarquardt(residuals, Eigen::VectorXd::Zero(layout.n), false, o);
  out.model = layout.model(initial, lm.x);
  for (Eigen::Index h = 0; h < stations; ++h) {
    out.eMo.emplace_back(st.ids[static_cast<std::size_t>(h)], perturbed(st.eMo_start[static_cast<std::size_t>(h)], lm.x.segment<6>(6 * h)));
  }
  for (int c = 0; c < 2; ++c) {
    for (ActiveRigJoint& j : out.model.joints[c]) j.point_in_E -= j.point_in_E.dot(j.axis_in_E) * j.axis_in_E;  // nearest {E}'s origin
  }
  out.iterations = lm.iterations;
  out.converged = lm.converged;
  out.rms_before = std::sqrt(2 * lm.initial_cost / static_cast<double>(rows));
  out.rms_after = std::sqrt(2 * lm.final_cost / static_cast<double>(rows));
  Eigen::VectorXd r;
  reprojection(views, st, lm.x, out.model, rows, r);
  perCameraRms(views, r, out.rms_after_camera);
  if (!finitePose(out.model.eMc_zero[0]) || !finitePose(out.model.eMc_zero[1])) throw DegenerateError("active rig: the refinement is not finite");
  return out;
}

}  // namespace asv
