// SPDX-License-Identifier: GPL-2.0-or-later
// StereoCameraSim (servo/components.h): both hand-mounted cameras rendered and detected, each on
// its own core, with the regions a camera looks in from frame to frame (tracking, the survey, the
// sparse regions of the realistic scene).
#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <string>

#include "geometry/error.h"
#include "sim/camera_sim.h"
#include "sim/worker.h"

namespace asv {

// ---- cameras ---------------------------------------------------------------------------------

struct StereoCameraSim::Impl {
  Impl(const SceneSpec& s, const TargetSpec& spec)
      : renderer(spec, s.tag_id),
        detector1(spec, true, s.detector_decimate, s.detector_quad_sigma),
        detector2(spec, true, s.detector_decimate, s.detector_quad_sigma),
        coarse1(spec, true, 2.0 * std::max(1.0, s.detector_decimate), s.detector_quad_sigma),
        coarse2(spec, true, 2.0 * std::max(1.0, s.detector_decimate), s.detector_quad_sigma) {
    if (s.realistic) {
      scene[0] = std::make_unique<SceneRenderer>(s.camera1, s.tag_id, s.tag_size_m, s.scene);
      scene[1] = std::make_unique<SceneRenderer>(s.camera2, s.tag_id, s.tag_size_m, s.scene);
      binned[0] = std::make_unique<AprilTagDetector>(spec, true, 1.0, s.detector_quad_sigma);
      binned[1] = std::make_unique<AprilTagDetector>(spec, true, 1.0, s.detector_quad_sigma);
    }
  }
  TagRenderer renderer;
  AprilTagDetector detector1, detector2;
  AprilTagDetector coarse1, coarse2;               ///< twice the decimation: where is the tag at all?
  std::optional<Eigen::AlignedBox2d> last_box[2];  ///< where each camera saw the tag in its previous frame
  int blind[2] = {0, 0};                           ///< consecutive frames without the tag
  // The realistic scene: a renderer per camera (each its own thread), a detector for binned images
  // (the binning is the decimation), where each camera saw every tag of the target's id (several
  // when another tag bears that id), and the last frame drawn (for reacquire()).
  std::unique_ptr<SceneRenderer> scene[2];
  std::unique_ptr<AprilTagDetector> binned[2];
  std::vector<Eigen::AlignedBox2d> boxes[2];
  SceneFrame last_frame[2];
  // Every tag each camera found in its last two frames (where a region's pixels will be read, see
  // predictTags), and the pixels a region draws.
  std::vector<TagDetection> seen[2], seen_before[2];
  // The regions of both cameras are shared out between the two cores (a camera following two tags
  // has twice the work of one following one): each core draws with its own mask and detector, into
  // its own canvas of each camera (canvas[camera][core]; a whole frame is drawn into
  // canvas[camera][0] and only read by both).
  PixelMask mask[2];
  vpImage<unsigned char> canvas[2][2];
  long sparse_regions[2] = {0, 0}, sparse_redrawn[2] = {0, 0};  ///< regions drawn sparse; of them, drawn again whole
  Worker second;  ///< the other core: camera 2's render and detection, and a share of both cameras' regions
  struct Capture;  ///< one realistic-scene frame of both cameras (captureScene)
};

namespace {
/// The boxes of every detection of tag `id`.
std::vector<Eigen::AlignedBox2d> tagBoxes(const std::vector<TagDetection>& detections, int id) {
  std::vector<Eigen::AlignedBox2d> boxes;
  for (const TagDetection& d : detections) {
    if (d.id != id) continue;
    Eigen::AlignedBox2d b;
    for (const Eigen::Vector2d& c : d.corners) b.extend(c);
    boxes.push_back(b);
  }
  return boxes;
}

/// The box of the last detection of tag `id`, if any.
std::optional<Eigen::AlignedBox2d> tagBox(const std::vector<TagDetection>& detections, int id) {
  const std::vector<Eigen::AlignedBox2d> boxes = tagBoxes(detections, id);
  if (boxes.empty()) return std::nullopt;
  return boxes.back();
}

/// The region searched around a box seen before: `fraction` of its size of margin, at least
/// `min_px`, for the motion in between; its origin on the detector's 8 px grid (where the
/// detector would move it anyway).
Eigen::AlignedBox2i searchRegion(const Eigen::AlignedBox2d& b, double fraction, double min_px) {
  const Eigen::Vector2d margin = (fraction * b.sizes()).cwiseMax(Eigen::Vector2d(min_px, min_px));
  const int x0 = std::max(0, static_cast<int>(std::floor(b.min().x() - margin.x()))) / 8 * 8;
  const int y0 = std::max(0, static_cast<int>(std::floor(b.min().y() - margin.y()))) / 8 * 8;
  return Eigen::AlignedBox2i(Eigen::Vector2i(x0, y0), Eigen::Vector2i(static_cast<int>(std::ceil(b.max().x() + margin.x())) + 1,
                                                                      static_cast<int>(std::ceil(b.max().y() + margin.y())) + 1));
}

/// Appends the detections of `more` that are not already in `all` (the same tag found from two
/// overlapping regions: the same id, corners within 2 px).
void mergeDetections(std::vector<TagDetection>& all, const std::vector<TagDetection>& more) {
  for (const TagDetection& d : more) {
    const bool dup = std::any_of(all.begin(), all.end(), [&](const TagDetection& e) {
      return e.id == d.id && e.corners.size() == d.corners.size() && !d.corners.empty() && (e.corners[0] - d.corners[0]).norm() < 2.0;
    });
    if (!dup) all.push_back(d);
  }
}

/// A box found in an image binned by d, in full-resolution pixels.
Eigen::AlignedBox2d unbinned(const Eigen::AlignedBox2d& b, int d) {
  const auto up = [d](const Eigen::Vector2d& p) { return Eigen::Vector2d((p.x() + 0.5) * d - 0.5, (p.y() + 0.5) * d - 0.5); };
  return Eigen::AlignedBox2d(up(b.min()), up(b.max()));
}

}  // namespace

TargetSpec SceneSpec::tagSpec() const {
  TargetSpec spec;
  spec.kind = TargetSpec::Kind::AprilTag;
  spec.family = "36h11";
  spec.tag_size_m = tag_size_m;
  return spec;
}

StereoCameraSim::StereoCameraSim(const SceneSpec& scene) : impl_(std::make_unique<Impl>(scene, scene.tagSpec())), scene_(scene) {
  if (scene.survey_period < 1) throw InputError("StereoCameraSim: survey_period must be >= 1 frame, got " + std::to_string(scene.survey_period));
}
StereoCameraSim::~StereoCameraSim() = default;

StereoCameraSim::Frame StereoCameraSim::capture(const Pose& rMe, std::int64_t frame, bool occluded) {
  return capture(Exposure{rMe, rMe, scene_.rMo, scene_.rMo}, frame, occluded, false);
}

namespace {
/// The true target pose in camera `eMc` at fraction s of the exposure.
Pose exposedPose(const StereoCameraSim::Exposure& x, const Pose& eMc, double s) {
  return (interpolate(x.rMe_open, x.rMe_close, s) * eMc).inverse() * interpolate(x.rMo_open, x.rMo_close, s);
}

/// Render options of camera 1 or 2 for frame `frame` (seeded by it).
RenderOptions frameOptions(const SceneSpec& scene, int camera, std::int64_t frame) {
  RenderOptions ro = scene.render;
  ro.seed = scene.render.seed + static_cast<std::uint64_t>(frame) * 2 + static_cast<std::uint64_t>(camera - 1);
  return ro;
}

/// What the realistic scene draws of camera `camera` in one frame.
SceneFrame sceneFrame(const SceneSpec& scene, const TagRenderer& renderer, int camera, const StereoCameraSim::Exposure& x, std::int64_t frame,
                      bool motion_blur) {
  const Pose& eMc = camera == 1 ? x.eMc1_true.value_or(scene.eMc1_true) : x.eMc2_true.value_or(scene.eMc2_true);
  const CameraModel& model = camera == 1 ? scene.camera1 : scene.camera2;
  const RenderOptions ro = frameOptions(scene, camera, frame);
  SceneFrame sf;
  const Pose mid = exposedPose(x, eMc, 0.5);
  sf.cMo = motion_blur ? renderer.motionSamples(model, exposedPose(x, eMc, 0.0), exposedPose(x, eMc, 1.0), ro) : std::vector<Pose>{mid};
  sf.time_s = std::isfinite(x.t_open_s) ? x.t_open_s : static_cast<double>(frame) * scene.frame_period_s;
  sf.seed = ro.seed;
  sf.noise_sigma = ro.noise_sigma;
  sf.blur_sigma_px = ro.blur_sigma_px;
  sf.exposure = ro.exposure;
  sf.supersample = ro.supersample;
  return sf;
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
/// A tag expected in a region of this frame: where its corners should be, and how far they may be
/// from there for the pixels drawn around them to hold all the detector reads.
struct PredictedTag {
  int id = -1;
  std::vector<Eigen::Vector2d> corners;
  double slack_px = 0;
};

/// The tags of the last frame lying inside region r (3 px from its edges, as the detector keeps
/// them), each moved on by its motion since the frame before (constant velocity), with a slack of
/// 1.5 px plus a fifth of that motion (6 px when there is no frame before to tell it). Empty when
/// a tag moves too fast for the pixels around it to be cheaper than the region (slack > 6 px).
std::vector<PredictedTag> predictTags(const std::vector<TagDetection>& last, const std::vector<TagDetection>& before, const Eigen::AlignedBox2i& r) {
  std::vector<PredictedTag> out;
  for (const TagDetection& d : last) {
    if (d.corners.size() != 4) continue;
    const bool inside = std::all_of(d.corners.begin(), d.corners.end(), [&](const Eigen::Vector2d& c) {
      return c.x() >= r.min().x() + 3 && c.y() >= r.min().y() + 3 && c.x() <= r.max().x() - 4 && c.y() <= r.max().y() - 4;
    });
    if (!inside) continue;
    const TagDetection* prev = nullptr;
    for (const TagDetection& e : before) {
      if (e.id != d.id || e.corners.size() != 4 || (e.corners[0] - d.corners[0]).norm() > 40) continue;
      if (!prev || (e.corners[0] - d.corners[0]).norm() < (prev->corners[0] - d.corners[0]).norm()) prev = &e;
    }
    PredictedTag t;
    t.id = d.id;
    double motion = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      const Eigen::Vector2d v = prev ? Eigen::Vector2d(d.corners[k] - prev->corners[k]) : Eigen::Vector2d::Zero();
      motion = std::max(motion, v.norm());
      t.corners.push_back(d.corners[k] + v);
    }
    // Measured on the default run: within 1.2 px of the prediction at up to 9.5 px of motion per frame.
    t.slack_px = prev ? 1.5 + 0.2 * motion : 6.0;
    if (t.slack_px > 6.0) return {};
    out.push_back(t);
  }
  return out;
}

/// The pixels libapriltag reads in region r at integer decimation `dec` when the tags found there
/// are those predicted (addAprilTagReads). False when they are not fewer than 60% of the region's
/// (the region is then drawn whole).
bool sparseMask(const std::vector<PredictedTag>& tags, const Eigen::AlignedBox2i& r, int dec, int W, int H, PixelMask& mask) {
  const int x0 = std::clamp(r.min().x(), 0, W), y0 = std::clamp(r.min().y(), 0, H), x1 = std::clamp(r.max().x(), x0, W), y1 = std::clamp(r.max().y(), y0, H);
  mask.reset(x0, y0, x1 - x0, y1 - y0);
  mask.addGrid(x0, y0, dec);
  for (const PredictedTag& t : tags)
    if (!addAprilTagReads(mask, t.corners, dec, t.slack_px)) return false;
  return static_cast<double>(mask.count()) < 0.6 * static_cast<double>(mask.width) * static_cast<double>(mask.height);
}

/// Whether a region's detections are the tags predicted there, each corner within its slack: then
/// every pixel the detector read was drawn (sparseMask).
bool asPredicted(const std::vector<TagDetection>& found, const std::vector<PredictedTag>& tags) {
  if (found.size() != tags.size()) return false;
  return std::all_of(tags.begin(), tags.end(), [&](const PredictedTag& t) {
    return std::any_of(found.begin(), found.end(), [&](const TagDetection& d) {
      if (d.id != t.id || d.corners.size() != 4) return false;
      for (std::size_t k = 0; k < 4; ++k)
        if ((d.corners[k] - t.corners[k]).norm() > t.slack_px) return false;
      return true;
    });
  });
}
}  // namespace

StereoCameraSim::Frame StereoCameraSim::capture(const Exposure& x, std::int64_t frame, bool occluded, bool motion_blur) {
  Frame f;
  const Pose eMc1 = x.eMc1_true.value_or(scene_.eMc1_true), eMc2 = x.eMc2_true.value_or(scene_.eMc2_true);
  f.c1Mo_true = exposedPose(x, eMc1, 0.5);
  f.c2Mo_true = exposedPose(x, eMc2, 0.5);
  const Pose open1 = motion_blur ? exposedPose(x, eMc1, 0.0) : f.c1Mo_true, close1 = motion_blur ? exposedPose(x, eMc1, 1.0) : f.c1Mo_true;
  const Pose open2 = motion_blur ? exposedPose(x, eMc2, 0.0) : f.c2Mo_true, close2 = motion_blur ? exposedPose(x, eMc2, 1.0) : f.c2Mo_true;
  const RenderOptions ro1 = frameOptions(scene_, 1, frame), ro2 = frameOptions(scene_, 2, frame);
  double render_s[2] = {0, 0}, detect_s[2] = {0, 0};
  const auto one = [&](int camera, const CameraModel& model, const Pose& cMo_open, const Pose& cMo_close, const RenderOptions& ro, AprilTagDetector& detector,
                       AprilTagDetector& coarse, vpImage<unsigned char>& image, CameraFeatures& features) {
    const int k = camera - 1;
    features.camera = camera;
    features.frame = frame;
    features.width = model.width();
    features.height = model.height();
    if (occluded) {
      image = vpImage<unsigned char>(static_cast<unsigned>(model.height()), static_cast<unsigned>(model.width()), ro.background);
      impl_->boxes[k].clear();
      impl_->seen_before[k] = std::move(impl_->seen[k]);
      impl_->seen[k].clear();
      return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    image = impl_->renderer.render(model, cMo_open, cMo_close, ro);  // equal poses: exactly the single-pose render
    render_s[k] = secondsSince(t0);
    const auto t1 = std::chrono::steady_clock::now();
    // Track: look first where the tag was in the previous frame (a margin of half its size, at
    // least 32 px, for the motion in between). Lost: find it at twice the decimation over the whole
    // image (a quarter of the cost) and detect it at full precision in that region. A tag too small
    // for the coarse pass is left to reacquire(), off the frame's critical path.
    std::optional<Eigen::AlignedBox2d>& box = impl_->last_box[k];
    int& blind = impl_->blind[k];
    const auto inRegion = [&](const Eigen::AlignedBox2d& b) {
      const Eigen::AlignedBox2i r = searchRegion(b, 0.5, 32);
      features.detections = detector.detect(image, r.min().x(), r.min().y(), r.max().x(), r.max().y());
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
    detect_s[k] = secondsSince(t1);
  };
  if (impl_->scene[0] && impl_->scene[1] && !occluded) {
    captureScene(x, frame, motion_blur, f, render_s, detect_s);
  } else {
    // The two cameras are independent: render and detect them on both cores.
    impl_->second.alongside([&] { one(2, scene_.camera2, open2, close2, ro2, impl_->detector2, impl_->coarse2, f.image2, f.features2); },
                            [&] { one(1, scene_.camera1, open1, close1, ro1, impl_->detector1, impl_->coarse1, f.image1, f.features1); });
  }
  f.render_s = std::max(render_s[0], render_s[1]);
  f.detect_s = std::max(detect_s[0], detect_s[1]);
  return f;
}

// The realistic scene: draw only what is read. Each tag of the target's id seen in the previous
// frame is looked for in a region around it; when one was lost (or none was seen), the whole image
// binned by twice the decimation finds where they are, and each is then detected at full
// resolution in its region.
struct StereoCameraSim::Impl::Capture {
  Impl& m;
  const SceneSpec& scene;
  const StereoCameraSim::Exposure& x;
  std::int64_t frame;
  bool motion_blur, whole, survey;
  StereoCameraSim::Frame& f;
  double* render_s;
  double* detect_s;
  const CameraModel* models[2];
  CameraFeatures* features[2];
  vpImage<unsigned char>* images[2];
  bool* wholes[2];
  AprilTagDetector* detectors[2];  // by core
  std::vector<TagDetection> found[2];
  std::vector<Eigen::AlignedBox2d> now[2];
  bool pass[2] = {false, false};

  Capture(Impl& impl, const SceneSpec& s, const StereoCameraSim::Exposure& exposure, std::int64_t n, bool blur, bool whole_frames,
          StereoCameraSim::Frame& out, double* rs, double* ds)
      : m(impl), scene(s), x(exposure), frame(n), motion_blur(blur), whole(whole_frames),
        // Every survey_period-th frame the whole image is looked over too: a camera that follows
        // one tag of the target's id must still notice another coming into view (the target
        // itself). By default every 16th, not every 8th: on the realistic scene a survey costs
        // 10-14 ms (libapriltag on the textured 320 x 256 image).
        survey(n >= 0 && n % s.survey_period == s.survey_period - 1), f(out), render_s(rs), detect_s(ds),
        models{&s.camera1, &s.camera2}, features{&out.features1, &out.features2}, images{&out.image1, &out.image2}, wholes{&out.whole1, &out.whole2},
        detectors{&impl.detector1, &impl.detector2} {}

  // Camera k's canvas on core t. Drawn into the camera's own canvases, allocated once: a frame
  // that is not drawn whole leaves its image empty (nobody reads it), and a canvas keeps whatever
  // earlier frames drew outside this frame's regions, which no detector reads
  // (Scene.TheDetectorReadsNoPixelOutsideTheAprilTagReadSet).
  vpImage<unsigned char>& canvasOf(int k, int t) { return m.canvas[k][whole ? 0 : t]; }

  /// 1. Camera k's frame: what is drawn, its canvases, and (whole frames) the whole image.
  void prepare(int k) {
    const CameraModel& model = *models[k];
    features[k]->camera = k + 1;
    features[k]->frame = frame;
    features[k]->width = model.width();
    features[k]->height = model.height();
    *wholes[k] = whole;
    m.last_frame[k] = sceneFrame(scene, m.renderer, k + 1, x, frame, motion_blur);
    for (vpImage<unsigned char>& canvas : m.canvas[k])
      if (canvas.getWidth() != static_cast<unsigned>(model.width()) || canvas.getHeight() != static_cast<unsigned>(model.height()))
        canvas.resize(static_cast<unsigned>(model.height()), static_cast<unsigned>(model.width()), 0);
    *images[k] = vpImage<unsigned char>();
    if (whole) {
      const auto t0 = std::chrono::steady_clock::now();
      m.scene[k]->render(m.last_frame[k], 1, 0, 0, model.width(), model.height(), m.canvas[k][0]);
      render_s[k] += secondsSince(t0);
    }
  }

  /// One region of camera k on core t: its detections, times and how it was drawn.
  struct Region {
    std::vector<TagDetection> dets;
    double render_s = 0, detect_s = 0;
    bool sparse = false, redrawn = false;
  };

  /// Draws region r of camera k (as_mask: the mask's pixels; whole frames: already drawn), then detects in it.
  std::vector<TagDetection> drawAndDetect(int k, int t, const Eigen::AlignedBox2i& r, bool as_mask, Region& out, std::chrono::steady_clock::time_point& t0) {
    const SceneRenderer& sr = *m.scene[k];
    const SceneFrame& sf = m.last_frame[k];
    vpImage<unsigned char>& canvas = canvasOf(k, t);
    if (as_mask) {
      // The region's other pixels cleared first: the detector reads none of them for the tags
      // predicted, but may for a quad that was not (which then fails to decode, or is found and
      // the region drawn whole), and what an earlier frame left there depends on which core drew
      // that frame's regions; cleared, the detections never do.
      const PixelMask& mask = m.mask[t];
      for (int y = mask.y0; y < mask.y0 + mask.height; ++y) std::fill_n(canvas[static_cast<unsigned>(y)] + mask.x0, mask.width, static_cast<unsigned char>(0));
      sr.renderPixels(sf, mask, canvas);
    } else if (!whole) {
      sr.render(sf, 1, r.min().x(), r.min().y(), r.max().x(), r.max().y(), canvas);
    }
    out.render_s += secondsSince(t0);
    t0 = std::chrono::steady_clock::now();
    std::vector<TagDetection> d = detectors[t]->detect(canvas, r.min().x(), r.min().y(), r.max().x(), r.max().y());
    out.detect_s += secondsSince(t0);
    return d;
  }

  /// `sparse_ok`: the region may be drawn as only the pixels the detector reads (its tags predicted
  /// from the last two frames); not a region around a tag the survey has just found.
  Region inRegion(int k, const Eigen::AlignedBox2d& b, bool sparse_ok, int t) {
    const SceneFrame& sf = m.last_frame[k];
    Region out;
    // A quarter of the box, at least 24 px: a tag that moved further is found by the whole-image pass.
    const Eigen::AlignedBox2i r = searchRegion(b, 0.25, 24);
    // The decimation by the tag's size: its black square kept >= 48 px wide in the decimated
    // image (up to 4; never below the scenario's).
    const double side = 0.8 * b.sizes().maxCoeff();  // the box spans the black square, seen at an angle
    const double dec = std::clamp(std::floor(side / 48.0), std::max(1.0, scene.detector_decimate), 4.0);
    detectors[t]->setDecimate(dec);
    // Where the tags are known from the last two frames, only the pixels the detector reads are
    // drawn (sparseMask); if it then finds other than what was predicted, the region is drawn
    // whole and detected again. A tag that was not there and is not found on those pixels is
    // found by the survey (every survey_period-th frame), whose regions are drawn whole.
    auto t0 = std::chrono::steady_clock::now();
    std::vector<PredictedTag> expect;
    if (sparse_ok && scene.sparse_regions && !whole && sf.blur_sigma_px == 0 && sf.supersample == 1 && dec == std::floor(dec)) {
      expect = predictTags(m.seen[k], m.seen_before[k], r);
      out.sparse = !expect.empty() && sparseMask(expect, r, static_cast<int>(dec), models[k]->width(), models[k]->height(), m.mask[t]);
    }
    out.dets = drawAndDetect(k, t, r, out.sparse, out, t0);
    if (out.sparse && !asPredicted(out.dets, expect)) {
      t0 = std::chrono::steady_clock::now();
      out.dets = drawAndDetect(k, t, r, false, out, t0);
      out.redrawn = true;
    }
    return out;
  }

  void account(int k, const Region& r) {
    render_s[k] += r.render_s;
    detect_s[k] += r.detect_s;
    m.sparse_regions[k] += r.sparse ? 1 : 0;
    m.sparse_redrawn[k] += r.redrawn ? 1 : 0;
  }

  /// 2. The regions around the tags each camera saw in its last frame, both cameras' together,
  /// largest first, each taken by whichever core is free.
  void lastRegions() {
    struct Job {
      int k;
      std::size_t box;
      double area;
      Region out;
    };
    std::vector<Job> jobs;
    for (int k = 0; k < 2; ++k)
      for (std::size_t i = 0; i < m.boxes[k].size(); ++i) jobs.push_back(Job{k, i, m.boxes[k][i].volume(), {}});
    std::vector<std::size_t> order(jobs.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return jobs[a].area > jobs[b].area; });
    std::atomic<std::size_t> next{0};
    const auto work = [&](int t) {
      for (std::size_t n = next++; n < jobs.size(); n = next++) {
        Job& j = jobs[order[n]];
        j.out = inRegion(j.k, m.boxes[j.k][j.box], true, t);
      }
    };
    if (jobs.size() > 1) m.second.alongside([&] { work(1); }, [&] { work(0); });
    else work(0);
    for (const Job& j : jobs) {  // in each camera's order of its boxes
      account(j.k, j.out);
      mergeDetections(found[j.k], j.out.dets);
    }
  }

  /// 3. Camera k on core t: the whole-image pass when a tag was lost, none was seen, or on a survey
  /// frame, and the regions of the tags it finds; then what the camera saw.
  void finish(int k, int t) {
    const CameraModel& model = *models[k];
    if (pass[k]) {
      const int bin = static_cast<int>(std::lround(2.0 * std::max(1.0, scene.detector_decimate)));
      auto t0 = std::chrono::steady_clock::now();
      vpImage<unsigned char> small;
      m.scene[k]->render(m.last_frame[k], bin, 0, 0, (model.width() + bin - 1) / bin, (model.height() + bin - 1) / bin, small);
      render_s[k] += secondsSince(t0);
      t0 = std::chrono::steady_clock::now();
      const std::vector<TagDetection> coarse_found = m.binned[k]->detect(small);
      detect_s[k] += secondsSince(t0);
      for (const Eigen::AlignedBox2d& b : tagBoxes(coarse_found, scene.tag_id)) {
        const Eigen::AlignedBox2d full = unbinned(b, bin);
        const bool known = std::any_of(now[k].begin(), now[k].end(), [&](const Eigen::AlignedBox2d& n) { return n.contains(full.center()); });
        if (known) continue;
        const Region r = inRegion(k, full, !survey, t);
        account(k, r);
        mergeDetections(found[k], r.dets);
      }
      now[k] = tagBoxes(found[k], scene.tag_id);
    }
    features[k]->detections = found[k];
    if (whole) swap(*images[k], m.canvas[k][0]);  // the whole frame goes out with the features; the next frame allocates another canvas
    m.seen_before[k] = std::move(m.seen[k]);
    m.seen[k] = std::move(found[k]);
    m.blind[k] = now[k].empty() ? m.blind[k] + 1 : 0;
    if (now[k].empty()) m.last_box[k].reset();
    else m.last_box[k] = now[k].front();
    m.boxes[k] = std::move(now[k]);
  }
};

void StereoCameraSim::captureScene(const Exposure& x, std::int64_t frame, bool motion_blur, Frame& f, double render_s[2], double detect_s[2]) {
  Impl::Capture c(*impl_, scene_, x, frame, motion_blur, whole_frames_, f, render_s, detect_s);
  if (c.whole) impl_->second.alongside([&] { c.prepare(1); }, [&] { c.prepare(0); });
  else for (int k = 0; k < 2; ++k) c.prepare(k);
  c.lastRegions();
  for (int k = 0; k < 2; ++k) {
    c.now[k] = tagBoxes(c.found[k], scene_.tag_id);
    c.pass[k] = c.survey || c.now[k].empty() || c.now[k].size() < impl_->boxes[k].size();
  }
  if (c.pass[0] && c.pass[1]) impl_->second.alongside([&] { c.finish(1, 1); }, [&] { c.finish(0, 0); });
  else for (int k = 0; k < 2; ++k) c.finish(k, 0);
}

StereoCameraSim::SparseCounts StereoCameraSim::sparseCounts() const {
  return SparseCounts{impl_->sparse_regions[0] + impl_->sparse_regions[1], impl_->sparse_redrawn[0] + impl_->sparse_redrawn[1]};
}

void StereoCameraSim::drawWhole(const Exposure& x, std::int64_t frame, bool occluded, bool motion_blur, Frame& f) const {
  for (int camera = 1; camera <= 2; ++camera) {
    bool& whole = camera == 1 ? f.whole1 : f.whole2;
    const std::unique_ptr<SceneRenderer>& sr = impl_->scene[camera - 1];
    if (whole || !sr) continue;
    vpImage<unsigned char>& image = camera == 1 ? f.image1 : f.image2;
    const CameraModel& model = camera == 1 ? scene_.camera1 : scene_.camera2;
    if (occluded) image = vpImage<unsigned char>(static_cast<unsigned>(model.height()), static_cast<unsigned>(model.width()), scene_.render.background);
    else image = sr->render(sceneFrame(scene_, impl_->renderer, camera, x, frame, motion_blur));
    whole = true;
  }
}

bool StereoCameraSim::reacquire(const Frame& frame) {
  bool any = false;
  AprilTagDetector* detectors[2] = {&impl_->detector1, &impl_->detector2};
  const vpImage<unsigned char>* images[2] = {&frame.image1, &frame.image2};
  for (int k = 0; k < 2; ++k) {
    // Every 4th frame without the tag, so a small tag is found within 4 frames at a quarter of the
    // cost of searching every frame.
    if (impl_->last_box[k] || impl_->blind[k] % 4 != 1 || (!impl_->scene[k] && images[k]->getSize() == 0)) continue;
    if (impl_->scene[k]) {
      // The whole image binned by the decimation: what the full-decimation search reads.
      const int bin = static_cast<int>(std::lround(std::max(1.0, scene_.detector_decimate)));
      const vpImage<unsigned char> small = impl_->scene[k]->render(impl_->last_frame[k], bin);
      impl_->boxes[k].clear();
      for (const Eigen::AlignedBox2d& b : tagBoxes(impl_->binned[k]->detect(small), scene_.tag_id)) impl_->boxes[k].push_back(unbinned(b, bin));
      if (!impl_->boxes[k].empty()) impl_->last_box[k] = impl_->boxes[k].front();
    } else {
      impl_->last_box[k] = tagBox(detectors[k]->detect(*images[k]), scene_.tag_id);
    }
    any = any || impl_->last_box[k].has_value();
  }
  return any;
}

void StereoCameraSim::warmUp(const Pose& rMe) {
  const Frame f = capture(rMe, -1);
  // The whole-image pass too, whichever path the capture took (the realistic scene: on the canvas).
  // Each detector on the canvas its core drew the whole-image pass's regions into (camera k on core k).
  impl_->detector1.detect(impl_->scene[0] && f.image1.getSize() == 0 ? impl_->canvas[0][0] : f.image1);
  impl_->detector2.detect(impl_->scene[1] && f.image2.getSize() == 0 ? impl_->canvas[1][1] : f.image2);
  for (int k = 0; k < 2; ++k) {
    impl_->last_box[k].reset();
    impl_->boxes[k].clear();
    impl_->blind[k] = 0;
    impl_->seen[k].clear();
    impl_->seen_before[k].clear();
  }
}

}  // namespace asv
