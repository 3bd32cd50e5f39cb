// SPDX-License-Identifier: GPL-2.0-or-later
#include "servo/components.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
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

// ---- cameras ---------------------------------------------------------------------------------

struct StereoCameraSim::Impl {
  Impl(const SceneSpec& s, const TargetSpec& spec)
      : renderer(spec, s.tag_id),
        detector1(spec, true, s.detector_decimate, s.detector_quad_sigma),
        detector2(spec, true, s.detector_decimate, s.detector_quad_sigma),
        coarse1(spec, true, 2.0 * std::max(1.0, s.detector_decimate), s.detector_quad_sigma),
        coarse2(spec, true, 2.0 * std::max(1.0, s.detector_decimate), s.detector_quad_sigma) {}
  TagRenderer renderer;
  AprilTagDetector detector1, detector2;
  AprilTagDetector coarse1, coarse2;               ///< twice the decimation: where is the tag at all?
  std::optional<Eigen::AlignedBox2d> last_box[2];  ///< where each camera saw the tag in its previous frame
  int blind[2] = {0, 0};                           ///< consecutive frames without the tag
};

namespace {
/// The bounding box of tag `id`'s corners among `detections` (the last one with that id), if any.
std::optional<Eigen::AlignedBox2d> tagBox(const std::vector<TagDetection>& detections, int id) {
  std::optional<Eigen::AlignedBox2d> box;
  for (const TagDetection& d : detections) {
    if (d.id != id) continue;
    box = Eigen::AlignedBox2d();
    for (const Eigen::Vector2d& c : d.corners) box->extend(c);
  }
  return box;
}

}  // namespace

TargetSpec SceneSpec::tagSpec() const {
  TargetSpec spec;
  spec.kind = TargetSpec::Kind::AprilTag;
  spec.family = "36h11";
  spec.tag_size_m = tag_size_m;
  return spec;
}

StereoCameraSim::StereoCameraSim(const SceneSpec& scene) : impl_(std::make_unique<Impl>(scene, scene.tagSpec())), scene_(scene) {}
StereoCameraSim::~StereoCameraSim() = default;

StereoCameraSim::Frame StereoCameraSim::capture(const Pose& rMe, std::int64_t frame, bool occluded) {
  return capture(Exposure{rMe, rMe, scene_.rMo, scene_.rMo}, frame, occluded, false);
}

StereoCameraSim::Frame StereoCameraSim::capture(const Exposure& x, std::int64_t frame, bool occluded, bool motion_blur) {
  Frame f;
  const auto cMo = [&](const Pose& eMc, double s) { return (interpolate(x.rMe_open, x.rMe_close, s) * eMc).inverse() * interpolate(x.rMo_open, x.rMo_close, s); };
  f.c1Mo_true = cMo(scene_.eMc1_true, 0.5);
  f.c2Mo_true = cMo(scene_.eMc2_true, 0.5);
  const Pose open1 = motion_blur ? cMo(scene_.eMc1_true, 0.0) : f.c1Mo_true, close1 = motion_blur ? cMo(scene_.eMc1_true, 1.0) : f.c1Mo_true;
  const Pose open2 = motion_blur ? cMo(scene_.eMc2_true, 0.0) : f.c2Mo_true, close2 = motion_blur ? cMo(scene_.eMc2_true, 1.0) : f.c2Mo_true;
  RenderOptions ro1 = scene_.render, ro2 = scene_.render;
  ro1.seed = scene_.render.seed + static_cast<std::uint64_t>(frame) * 2;
  ro2.seed = ro1.seed + 1;
  double render_s[2] = {0, 0};
  const auto one = [&](int camera, const CameraModel& model, const Pose& cMo_open, const Pose& cMo_close, const RenderOptions& ro, AprilTagDetector& detector,
                       AprilTagDetector& coarse, vpImage<unsigned char>& image, CameraFeatures& features) {
    features.camera = camera;
    features.frame = frame;
    features.width = model.width();
    features.height = model.height();
    if (occluded) {
      image = vpImage<unsigned char>(static_cast<unsigned>(model.height()), static_cast<unsigned>(model.width()), ro.background);
      return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    image = impl_->renderer.render(model, cMo_open, cMo_close, ro);  // equal poses: exactly the single-pose render
    render_s[camera - 1] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // Track: look first where the tag was in the previous frame (a margin of half its size, at
    // least 32 px, for the motion in between). Lost: find it at twice the decimation over the whole
    // image (a quarter of the cost) and detect it at full precision in that region. A tag too small
    // for the coarse pass is left to reacquire(), off the frame's critical path.
    std::optional<Eigen::AlignedBox2d>& box = impl_->last_box[camera - 1];
    int& blind = impl_->blind[camera - 1];
    const auto inRegion = [&](const Eigen::AlignedBox2d& b) {
      const Eigen::Vector2d margin = (0.5 * b.sizes()).cwiseMax(Eigen::Vector2d(32, 32));
      features.detections = detector.detect(image, static_cast<int>(std::floor(b.min().x() - margin.x())),
                                            static_cast<int>(std::floor(b.min().y() - margin.y())),
                                            static_cast<int>(std::ceil(b.max().x() + margin.x())) + 1,
                                            static_cast<int>(std::ceil(b.max().y() + margin.y())) + 1);
      return tagBox(features.detections, scene_.tag_id).has_value();
    };
    bool found = box && inRegion(*box);
    if (!found) {
      const std::optional<Eigen::AlignedBox2d> seen = tagBox(coarse.detect(image), scene_.tag_id);
      found = seen && inRegion(*seen);
    }
    if (!found) features.detections.clear();
    blind = found ? 0 : blind + 1;
    box = tagBox(features.detections, scene_.tag_id);
  };
  // The two cameras are independent: render and detect them on both cores.
  auto second = std::async(std::launch::async, [&] {
    one(2, scene_.camera2, open2, close2, ro2, impl_->detector2, impl_->coarse2, f.image2, f.features2);
  });
  one(1, scene_.camera1, open1, close1, ro1, impl_->detector1, impl_->coarse1, f.image1, f.features1);
  second.get();
  f.render_s = std::max(render_s[0], render_s[1]);
  return f;
}

bool StereoCameraSim::reacquire(const Frame& frame) {
  bool any = false;
  AprilTagDetector* detectors[2] = {&impl_->detector1, &impl_->detector2};
  const vpImage<unsigned char>* images[2] = {&frame.image1, &frame.image2};
  for (int k = 0; k < 2; ++k) {
    // Every 4th frame without the tag, so a small tag is found within 4 frames at a quarter of the
    // cost of searching every frame.
    if (impl_->last_box[k] || impl_->blind[k] % 4 != 1 || images[k]->getSize() == 0) continue;
    impl_->last_box[k] = tagBox(detectors[k]->detect(*images[k]), scene_.tag_id);
    any = any || impl_->last_box[k].has_value();
  }
  return any;
}

void StereoCameraSim::warmUp(const Pose& rMe) {
  const Frame f = capture(rMe, -1);
  impl_->detector1.detect(f.image1);  // the whole-image pass too, whichever path the capture took
  impl_->detector2.detect(f.image2);
  for (int k = 0; k < 2; ++k) {
    impl_->last_box[k].reset();
    impl_->blind[k] = 0;
  }
}

// ---- estimator -------------------------------------------------------------------------------

StereoPoseEstimator::StereoPoseEstimator(const CameraModel& camera1, const CameraModel& camera2, const Pose& eMc1, const Pose& eMc2,
                                         int tag_id, double tag_size_m)
    : camera1_(camera1), camera2_(camera2), eMc1_(eMc1), eMc2_(eMc2), rig_(camera1, camera2, eMc2.inverse() * eMc1), tag_id_(tag_id) {
  if (!(tag_size_m > 0) || !std::isfinite(tag_size_m)) throw InputError("estimator: tag size must be a positive length in m");
  const double s = 0.5 * tag_size_m;  // ViSP's getTagsPoints3D order, as the detector reports corners
  object_ = {{-s, -s, 0}, {s, -s, 0}, {s, s, 0}, {-s, s, 0}};
}

TargetEstimate StereoPoseEstimator::estimate(const CameraFeatures* f1, const CameraFeatures* f2) const {
  const auto find = [&](const CameraFeatures* f) -> const TagDetection* {
    if (!f) return nullptr;
    for (const TagDetection& d : f->detections) {
      if (d.id == tag_id_ && d.corners.size() == 4) return &d;
    }
    return nullptr;
  };
  const TagDetection* d1 = find(f1);
  const TagDetection* d2 = find(f2);
  TargetEstimate out;
  try {
    if (d1 && d2) {
      out.c1Mo = stereoTargetPose(rig_, object_, d1->corners, d2->corners).c1Mo;
      out.cameras = 2;
    } else if (d1) {
      out.c1Mo = estimateTargetPose(object_, d1->corners, camera1_.toVisp()).cMo;
      out.cameras = 1;
    } else if (d2) {
      out.c1Mo = eMc1_.inverse() * eMc2_ * estimateTargetPose(object_, d2->corners, camera2_.toVisp()).cMo;
      out.cameras = 1;
    }
  } catch (const Error&) {
    out = TargetEstimate();  // a degenerate measurement is treated as no measurement
  }
  if (out.c1Mo && !(out.c1Mo->t.allFinite() && std::isfinite(out.c1Mo->q.w) && out.c1Mo->t.z() > 0)) out = TargetEstimate();
  return out;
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
