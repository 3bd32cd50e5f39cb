// SPDX-License-Identifier: GPL-2.0-or-later
#include "vision/target_finder.h"

#include <algorithm>

#include <visp3/core/vpPoint.h>
#include <visp3/detection/vpDetectorAprilTag.h>

#include "geometry/error.h"
#include "geometry/visp_bridge.h"
#include "vision/detector.h"

namespace asv {

struct TargetFinder::Impl {
  TargetSpec spec;
  bool visp_compatible = false;
  std::unique_ptr<AprilTagDetector> tags;       // asv: corners shifted by -0.5 px
  std::unique_ptr<vpDetectorAprilTag> visp;     // ViSP's tutorials: getPose, HOMOGRAPHY_VIRTUAL_VS
};

TargetFinder::TargetFinder(const TargetSpec& spec, bool visp_compatible) : impl_(std::make_unique<Impl>()) {
  impl_->spec = spec;
  impl_->visp_compatible = visp_compatible;
  if (spec.kind == TargetSpec::Kind::Chessboard) return;
  if (visp_compatible && spec.kind == TargetSpec::Kind::AprilTag) {
    impl_->visp = std::make_unique<vpDetectorAprilTag>(vpDetectorAprilTag::TAG_36h11);
    impl_->visp->setAprilTagPoseEstimationMethod(vpDetectorAprilTag::HOMOGRAPHY_VIRTUAL_VS);
  } else {
    impl_->tags = std::make_unique<AprilTagDetector>(spec, true);
  }
}

TargetFinder::~TargetFinder() = default;

std::optional<TargetPose> TargetFinder::find(const vpImage<unsigned char>& image, const vpCameraParameters& cam) {
  if (impl_->visp) {
    std::vector<vpHomogeneousMatrix> poses;
    impl_->visp->detect(image, impl_->spec.tag_size_m, cam, poses);
    const std::vector<int> ids = impl_->visp->getTagsId();
    const auto found = std::find_if(ids.begin(), ids.end(), [this](int id) { return impl_->spec.tag_id < 0 || id == impl_->spec.tag_id; });
    if (poses.empty() || found == ids.end()) return std::nullopt;
    const auto k_tag = static_cast<std::size_t>(found - ids.begin());
    TargetPose out;
    out.cMo = visp::fromVisp(poses[k_tag]);
    const std::vector<vpImagePoint> corners = impl_->visp->getTagsCorners()[k_tag];
    const std::vector<vpPoint> pts = impl_->visp->getTagsPoints3D({*found}, {{*found, impl_->spec.tag_size_m}}).front();
    std::vector<Eigen::Vector3d> object;
    std::vector<Eigen::Vector2d> pixels;
    for (std::size_t k = 0; k < corners.size(); ++k) {
      object.emplace_back(pts[k].get_oX(), pts[k].get_oY(), pts[k].get_oZ());
      pixels.emplace_back(corners[k].get_u(), corners[k].get_v());
    }
    out.reprojection_rms_px = reprojectionRms(object, pixels, cam, out.cMo);
    return out;
  }
  return findWith(image, [&cam](const auto& object, const auto& pixels) { return estimateTargetPose(object, pixels, cam); });
}

std::optional<TargetPose> TargetFinder::find(const vpImage<unsigned char>& image, const CameraModel& cam) {
  if (impl_->visp) {
    if (cam.hasLens()) throw InputError("ViSP-compatible AprilTag poses (vpDetectorAprilTag::getPose) need a ViSP camera model, not a lens model");
    return find(image, cam.toVisp());
  }
  return findWith(image, [&cam](const auto& object, const auto& pixels) { return estimateTargetPose(object, pixels, cam); });
}

std::optional<TargetPoints> targetPoints(const TargetSpec& spec, const std::vector<TagDetection>& tags) {
  if (spec.kind == TargetSpec::Kind::Chessboard) throw InputError("a chessboard target is not made of AprilTags: its points come from the image");
  TargetPoints p;
  if (spec.kind == TargetSpec::Kind::AprilGrid) {
    // Every grid tag seen: its four corners at their place on the grid (at least 2 tags).
    if (aprilGridCorrespondences(spec, tags, p.object, p.pixels) < 2) return std::nullopt;
    return p;
  }
  const auto tag = std::find_if(tags.begin(), tags.end(), [&spec](const TagDetection& t) {
    return (spec.tag_id < 0 || t.id == spec.tag_id) && t.corners.size() == 4;
  });
  if (tag == tags.end()) return std::nullopt;
  const double s = 0.5 * spec.tag_size_m;
  p.object = {{-s, -s, 0}, {s, -s, 0}, {s, s, 0}, {-s, s, 0}};
  p.pixels = tag->corners;
  return p;
}

std::vector<TagDetection> TargetFinder::tags(const vpImage<unsigned char>& image, const std::optional<PixelRegion>& region) {
  if (impl_->spec.kind == TargetSpec::Kind::Chessboard) throw InputError("TargetFinder::tags: a chessboard target has no tags");
  if (!impl_->tags) throw InputError("TargetFinder::tags: ViSP-compatible AprilTag poses come from ViSP's detector, not from corners");
  if (!region) return impl_->tags->detect(image);
  return impl_->tags->detect(image, region->x0, region->y0, region->x1, region->y1);
}

std::optional<TargetPoints> TargetFinder::points(const vpImage<unsigned char>& image) {
  const TargetSpec& spec = impl_->spec;
  if (spec.kind != TargetSpec::Kind::Chessboard) return targetPoints(spec, tags(image));
  TargetPoints p;
  if (!detectChessboard(image, spec, p.pixels)) return std::nullopt;
  p.object = chessboardPoints(spec);
  return p;
}

std::optional<TargetPoints> TargetFinder::points(const vpImage<unsigned char>& image, const PixelRegion& region) {
  const TargetSpec& spec = impl_->spec;
  const int w = static_cast<int>(image.getWidth()), h = static_cast<int>(image.getHeight());
  const int x0 = std::clamp(region.x0, 0, w), x1 = std::clamp(region.x1, x0, w);
  const int y0 = std::clamp(region.y0, 0, h), y1 = std::clamp(region.y1, y0, h);
  if (x1 - x0 < 8 || y1 - y0 < 8) return std::nullopt;
  if (spec.kind != TargetSpec::Kind::Chessboard) return targetPoints(spec, tags(image, PixelRegion{x0, y0, x1, y1}));
  vpImage<unsigned char> crop(static_cast<unsigned>(y1 - y0), static_cast<unsigned>(x1 - x0));
  for (int r = y0; r < y1; ++r) std::copy(image[r] + x0, image[r] + x1, crop[r - y0]);
  TargetPoints p;
  if (!detectChessboard(crop, spec, p.pixels)) return std::nullopt;
  for (Eigen::Vector2d& px : p.pixels) px += Eigen::Vector2d(x0, y0);
  p.object = chessboardPoints(spec);
  return p;
}

std::optional<TargetPose> TargetFinder::findWith(const vpImage<unsigned char>& image, const Estimate& estimate) {
  const std::optional<TargetPoints> p = points(image);
  if (!p) return std::nullopt;
  return estimate(p->object, p->pixels);
}

std::optional<TargetPose> targetPoseFromImage(const vpImage<unsigned char>& image, const TargetSpec& spec,
                                              const vpCameraParameters& cam, bool visp_compatible) {
  return TargetFinder(spec, visp_compatible).find(image, cam);
}

}  // namespace asv
