// SPDX-License-Identifier: GPL-2.0-or-later
#include "vision/target_pose.h"

#include <cmath>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/core/vpPixelMeterConversion.h>
#include <visp3/core/vpPoint.h>
#include <visp3/vision/vpPose.h>

#include "geometry/error.h"
#include "geometry/visp_bridge.h"

namespace asv {

namespace {
double reprojectionRms(const std::vector<Eigen::Vector3d>& object, const std::vector<Eigen::Vector2d>& pixels,
                       const vpCameraParameters& cam, const Pose& cMo) {
  double sum = 0;
  for (std::size_t i = 0; i < object.size(); ++i) {
    const Eigen::Vector3d Pc = cMo.act(object[i]);
    double u = 0, v = 0;
    vpMeterPixelConversion::convertPoint(cam, Pc.x() / Pc.z(), Pc.y() / Pc.z(), u, v);
    sum += (Eigen::Vector2d(u, v) - pixels[i]).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(object.size()));
}
}  // namespace

TargetPose estimateTargetPose(const std::vector<Eigen::Vector3d>& object, const std::vector<Eigen::Vector2d>& pixels,
                              const vpCameraParameters& cam) {
  if (object.size() != pixels.size() || object.size() < 4) {
    throw InputError("target pose: need >= 4 paired points, got " + std::to_string(object.size()) + " and " +
                     std::to_string(pixels.size()));
  }
  vpPose pose;
  for (std::size_t i = 0; i < object.size(); ++i) {
    if (!object[i].allFinite() || !pixels[i].allFinite()) throw InputError("target pose: point " + std::to_string(i) + " is not finite");
    vpPoint p(object[i].x(), object[i].y(), object[i].z());
    double x = 0, y = 0;
    vpPixelMeterConversion::convertPoint(cam, pixels[i].x(), pixels[i].y(), x, y);
    p.set_x(x);
    p.set_y(y);
    pose.addPoint(p);
  }
  vpHomogeneousMatrix cMo;
  try {
    // As ViSP's tutorials: Dementhon and Lagrange, keep the lower residual, then virtual visual servoing.
    vpHomogeneousMatrix cMo_d, cMo_l;
    const bool ok_d = pose.computePose(vpPose::DEMENTHON, cMo_d);
    const bool ok_l = pose.computePose(vpPose::LAGRANGE, cMo_l);
    if (!ok_d && !ok_l) throw DegenerateError("target pose: neither Dementhon nor Lagrange found a pose");
    const double r_d = ok_d ? pose.computeResidual(cMo_d) : INFINITY, r_l = ok_l ? pose.computeResidual(cMo_l) : INFINITY;
    cMo = r_d < r_l ? cMo_d : cMo_l;
    if (!pose.computePose(vpPose::VIRTUAL_VS, cMo)) throw DegenerateError("target pose: virtual visual servoing failed");
  } catch (const vpException& e) {
    throw DegenerateError(std::string("target pose: vpPose failed: ") + e.what());
  }
  TargetPose out;
  out.cMo = visp::fromVisp(cMo);
  out.reprojection_rms_px = reprojectionRms(object, pixels, cam, out.cMo);
  return out;
}

}  // namespace asv

#include <visp3/detection/vpDetectorAprilTag.h>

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
  const TargetSpec& spec = impl_->spec;
  if (spec.kind == TargetSpec::Kind::Chessboard) {
    std::vector<Eigen::Vector2d> corners;
    if (!detectChessboard(image, spec, corners)) return std::nullopt;
    return estimateTargetPose(chessboardPoints(spec), corners, cam);
  }
  if (impl_->visp) {
    std::vector<vpHomogeneousMatrix> poses;
    impl_->visp->detect(image, spec.tag_size_m, cam, poses);
    if (poses.empty()) return std::nullopt;
    TargetPose out;
    out.cMo = visp::fromVisp(poses.front());
    const std::vector<int> ids = impl_->visp->getTagsId();
    const std::vector<vpImagePoint> corners = impl_->visp->getTagsCorners().front();
    const std::vector<vpPoint> pts = impl_->visp->getTagsPoints3D(ids, {{ids.front(), spec.tag_size_m}}).front();
    std::vector<Eigen::Vector3d> object;
    std::vector<Eigen::Vector2d> pixels;
    for (std::size_t k = 0; k < corners.size(); ++k) {
      object.emplace_back(pts[k].get_oX(), pts[k].get_oY(), pts[k].get_oZ());
      pixels.emplace_back(corners[k].get_u(), corners[k].get_v());
    }
    out.reprojection_rms_px = reprojectionRms(object, pixels, cam, out.cMo);
    return out;
  }
  const std::vector<TagDetection> tags = impl_->tags->detect(image);
  if (spec.kind == TargetSpec::Kind::AprilGrid) {
    // Every grid tag seen: its four corners at their place on the grid (at least 2 tags).
    std::vector<Eigen::Vector3d> object;
    std::vector<Eigen::Vector2d> pixels;
    if (aprilGridCorrespondences(spec, tags, object, pixels) < 2) return std::nullopt;
    return estimateTargetPose(object, pixels, cam);
  }
  if (tags.empty()) return std::nullopt;
  return estimateTargetPose(tags.front().object, tags.front().corners, cam);
}

std::optional<TargetPose> targetPoseFromImage(const vpImage<unsigned char>& image, const TargetSpec& spec,
                                              const vpCameraParameters& cam, bool visp_compatible) {
  return TargetFinder(spec, visp_compatible).find(image, cam);
}

}  // namespace asv
