// SPDX-License-Identifier: GPL-2.0-or-later
#include "servo/components.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "geometry/error.h"
#include "stereo/general_solution.h"
#include "stereo/target_pose_stereo.h"
#include "vision/target_pose.h"
#include "geometry/units.h"

namespace asv {
const char* toString(ServoState s) {
  switch (s) {
    case ServoState::Servoing: return "SERVOING";
    case ServoState::OneCamera: return "ONE_CAMERA";
    case ServoState::TargetLost: return "TARGET_LOST";
    case ServoState::Recovered: return "RECOVERED";
    case ServoState::StalePose: return "STALE_POSE";
    case ServoState::Predicting: return "PREDICTING";
  }
  return "?";
}

// ---- estimator -------------------------------------------------------------------------------

StereoPoseEstimator::StereoPoseEstimator(const CameraModel& camera1, const CameraModel& camera2, const Pose& eMc1, const Pose& eMc2,
                                         int tag_id, double tag_size_m)
    : camera1_(camera1), camera2_(camera2), eMc1_(eMc1), eMc2_(eMc2), rig_(camera1, camera2, eMc2.inverse() * eMc1), tag_id_(tag_id), tag_size_m_(tag_size_m) {
  if (!(tag_size_m > 0) || !std::isfinite(tag_size_m)) throw InputError("estimator: tag size must be a positive length in m");
  const double s = 0.5 * tag_size_m;  // ViSP's getTagsPoints3D order, as the detector reports corners
  object_ = {{-s, -s, 0}, {s, -s, 0}, {s, s, 0}, {-s, s, 0}};
}

namespace {
/// A tag's mean edge length from the reconstruction of its 4 corners by the rig, if the two
/// detections are the same physical tag (every corner reconstructed, rays meeting within 20 px: a
/// rig calibrated 1 deg off still pairs the target with itself).
std::optional<double> pairedEdge(const StereoRig& rig, const TagDetection& a, const TagDetection& b) {
  constexpr double kMaxCorrectionPx = 20.0;
  Eigen::Vector3d P[4];
  for (int i = 0; i < 4; ++i) {
    const StereoPoint p = reconstruct(rig, a.corners[static_cast<std::size_t>(i)], b.corners[static_cast<std::size_t>(i)]);
    if (p.status != PointStatus::Ok && p.status != PointStatus::NearSingular) return std::nullopt;
    if (!(p.reprojection_px.maxCoeff() <= kMaxCorrectionPx) || !(p.P_c1.z() > 0)) return std::nullopt;
    P[i] = p.P_c1;
  }
  double edge = 0;
  for (int i = 0; i < 4; ++i) edge += (P[(i + 1) % 4] - P[i]).norm();
  return edge / 4;
}
}  // namespace

std::vector<const TagDetection*> StereoPoseEstimator::uncontradicted(int k, const std::vector<const TagDetection*>& candidates,
                                                                     const std::vector<const TagDetection*>& seen_by_other) const {
  // Each candidate's monocular pose (at the target's size) puts the tag somewhere in the other
  // camera: if it lies well inside that image and the other camera saw no tag of the target's id
  // there, the candidate is not the target (a smaller or larger tag seen at the wrong distance).
  constexpr double kInsidePx = 8.0;
  const CameraModel& own = k == 0 ? camera1_ : camera2_;
  const CameraModel& other = k == 0 ? camera2_ : camera1_;
  const Pose otherMown = k == 0 ? eMc2_.inverse() * eMc1_ : eMc1_.inverse() * eMc2_;
  std::vector<const TagDetection*> kept;
  for (const TagDetection* d : candidates) {
    bool contradicted = false;
    try {
      const Pose oMt = otherMown * estimateTargetPose(object_, d->corners, own).cMo;
      Eigen::AlignedBox2d box;
      bool inside = true;
      for (const Eigen::Vector3d& corner : object_) {
        const Eigen::Vector3d P = 1.25 * corner;  // the outer square, white border included: what detection needs
        Eigen::Vector2d uv;
        inside = inside && other.project(oMt.act(P), uv) && uv.x() >= kInsidePx && uv.y() >= kInsidePx && uv.x() <= other.width() - 1 - kInsidePx &&
                 uv.y() <= other.height() - 1 - kInsidePx;
        if (inside) box.extend(uv);
      }
      if (inside) {
        const double near = std::max(10.0, 0.2 * box.diagonal().norm());
        contradicted = std::none_of(seen_by_other.begin(), seen_by_other.end(), [&](const TagDetection* e) {
          Eigen::Vector2d centre = Eigen::Vector2d::Zero();
          for (const Eigen::Vector2d& c : e->corners) centre += 0.25 * c;
          return (centre - box.center()).norm() <= near;
        });
      }
    } catch (const Error&) {
      contradicted = false;  // no pose: no evidence either way
    }
    if (!contradicted) kept.push_back(d);
  }
  return kept;
}

TargetEstimate StereoPoseEstimator::estimate(const CameraFeatures* f1, const CameraFeatures* f2) const {
  TargetEstimate out;
  // The candidates: every detection of the target's id; the rest is foreign.
  std::vector<const TagDetection*> c[2];
  const CameraFeatures* fs[2] = {f1, f2};
  for (int k = 0; k < 2; ++k) {
    if (!fs[k]) continue;
    for (const TagDetection& d : fs[k]->detections) {
      if (d.id == tag_id_ && d.corners.size() == 4) c[k].push_back(&d);
      else ++out.foreign;
    }
  }
  // Several candidates: a pair across the cameras whose rays meet is one physical tag; its size
  // tells the target from another tag of the same id.
  const TagDetection* d1 = c[0].size() == 1 ? c[0][0] : nullptr;
  const TagDetection* d2 = c[1].size() == 1 ? c[1][0] : nullptr;
  if ((!c[0].empty() && !c[1].empty()) || c[0].size() > 1 || c[1].size() > 1) {
    constexpr double kSizeTolerance = 0.15;
    std::vector<bool> other[2] = {std::vector<bool>(c[0].size()), std::vector<bool>(c[1].size())};
    double best = kSizeTolerance;
    d1 = d2 = nullptr;
    for (std::size_t i = 0; i < c[0].size(); ++i) {
      for (std::size_t j = 0; j < c[1].size(); ++j) {
        std::optional<double> edge;
        try {
          edge = pairedEdge(rig_, *c[0][i], *c[1][j]);
        } catch (const Error&) {
          edge.reset();
        }
        if (!edge) continue;
        const double off = std::abs(*edge / tag_size_m_ - 1.0);
        if (off > kSizeTolerance) {
          other[0][i] = other[1][j] = true;
        } else if (off <= best) {
          best = off;
          d1 = c[0][i];
          d2 = c[1][j];
        }
      }
    }
    for (int k = 0; k < 2; ++k) {
      for (bool o : other[k]) out.wrong_size += o;
    }
    if (!d1) {
      // No pair of the right size. What is left of each camera's candidates, less those the other
      // camera contradicts (it would have seen them and did not).
      std::vector<const TagDetection*> left[2];
      for (int k = 0; k < 2; ++k) {
        for (std::size_t i = 0; i < c[k].size(); ++i) {
          if (!other[k][i]) left[k].push_back(c[k][i]);
        }
      }
      std::vector<const TagDetection*> kept[2];
      for (int k = 0; k < 2; ++k) kept[k] = fs[1 - k] && !left[k].empty() ? uncontradicted(k, left[k], c[1 - k]) : left[k];
      if (kept[0].size() == 1 && kept[1].size() == 1) {
        // One each, neither contradicted, their rays more than 20 px apart: the same tag seen
        // through a poorly calibrated rig; stereo as ever.
        d1 = kept[0][0];
        d2 = kept[1][0];
      } else if (kept[0].size() == 1 && kept[1].empty()) {
        d1 = kept[0][0];
      } else if (kept[1].size() == 1 && kept[0].empty()) {
        d2 = kept[1][0];
      } else {
        out.ambiguous = kept[0].size() + kept[1].size() > 0;
      }
    }
    out.foreign += static_cast<int>(c[0].size() + c[1].size()) - (d1 != nullptr) - (d2 != nullptr);
  }
  measure(d1, d2, out);
  return out;
}

void StereoPoseEstimator::measure(const TagDetection* d1, const TagDetection* d2, TargetEstimate& out) const {
  try {
    if (d1 && d2) {
      out.c1Mo = stereoTargetPose(rig_, object_, d1->corners, d2->corners).c1Mo;
      out.cameras = 2;
    } else if (d1) {
      out.c1Mo = estimateTargetPose(object_, d1->corners, camera1_).cMo;
      out.cameras = 1;
    } else if (d2) {
      out.c1Mo = eMc1_.inverse() * eMc2_ * estimateTargetPose(object_, d2->corners, camera2_).cMo;
      out.cameras = 1;
    }
  } catch (const Error&) {
    out.c1Mo.reset();  // a degenerate measurement is treated as no measurement
    out.cameras = 0;
  }
  if (out.c1Mo && !(out.c1Mo->t.allFinite() && std::isfinite(out.c1Mo->q.w) && out.c1Mo->t.z() > 0)) {
    out.c1Mo.reset();
    out.cameras = 0;
  }
}

void StereoPoseEstimator::setRig(const Pose& eMc1, const Pose& eMc2) {
  rig_ = StereoRig(camera1_, camera2_, eMc2.inverse() * eMc1);
  eMc1_ = eMc1;
  eMc2_ = eMc2;
}

TargetEstimate StereoPoseEstimator::warmUp(const Pose& c1Mo) const {
  const Pose c2Mo = eMc2_.inverse() * eMc1_ * c1Mo;
  CameraFeatures f[2];
  const CameraModel* models[2] = {&camera1_, &camera2_};
  const Pose* poses[2] = {&c1Mo, &c2Mo};
  for (int k = 0; k < 2; ++k) {
    f[k].camera = k + 1;
    f[k].width = models[k]->width();
    f[k].height = models[k]->height();
    TagDetection d;
    d.id = tag_id_;
    for (const Eigen::Vector3d& P : object_) d.corners.push_back(models[k]->project(poses[k]->act(P)));
    f[k].detections.push_back(d);
  }
  return estimate(&f[0], &f[1]);
}

// ---- controller ------------------------------------------------------------------------------

ServoController::ServoController(const ScrewChain& robot, const Pose& eMc1, const Pose& cdMo, const PbvsOptions& options,
                                 double converged_translation_mm, double converged_rotation_deg)
    : robot_(robot),
      pbvs_(robot, eMc1, cdMo, options),
      cdMo_(cdMo),
      conv_t_mm_(converged_translation_mm),
      conv_r_deg_(converged_rotation_deg) {}

ServoController::Output ServoController::hold(ServoState state) {
  Output out;
  out.state = state;
  out.qdot = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot_.dof()));
  if (state == ServoState::TargetLost || state == ServoState::StalePose) was_lost_ = true;
  return out;
}

ServoController::Output ServoController::step(const TargetEstimate& estimate, const Eigen::VectorXd& q, double dt) {
  robot_.checkJoints(q, "controller joints");
  if (!estimate.c1Mo) return hold(ServoState::TargetLost);
  Output out = hold(ServoState::Servoing);
  ++iterations_;
  // The first measured step after a loss is RECOVERED, whichever cameras see the tag again.
  out.state = was_lost_ ? ServoState::Recovered : estimate.cameras == 2 ? ServoState::Servoing : ServoState::OneCamera;
  was_lost_ = false;
  const PoseDistance e = distance(pbvs_.error(*estimate.c1Mo), Pose());
  out.estimated_translation_mm = e.translation_m * 1e3;
  out.estimated_rotation_deg = e.rotation_rad * kDegPerRad;
  if (out.estimated_translation_mm < conv_t_mm_ && out.estimated_rotation_deg < conv_r_deg_) {
    out.converged = true;
    return out;
  }
  out.v_c = pbvs_.cameraVelocity(*estimate.c1Mo);
  out.qdot = pbvs_.jointVelocities(q, out.v_c, dt);
  return out;
}

}  // namespace asv
