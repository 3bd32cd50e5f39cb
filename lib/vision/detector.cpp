// SPDX-License-Identifier: GPL-2.0-or-later
#include "vision/detector.h"

#include <algorithm>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <visp3/core/vpImageConvert.h>
#include <visp3/core/vpPoint.h>
#include <visp3/detection/vpDetectorAprilTag.h>

#include "geometry/error.h"

namespace asv {

bool detectChessboard(const vpImage<unsigned char>& image, const TargetSpec& spec, std::vector<Eigen::Vector2d>& corners) {
  if (spec.kind != TargetSpec::Kind::Chessboard) throw InputError("detectChessboard: the target is not a chessboard");
  cv::Mat mat;
  vpImageConvert::convert(image, mat);
  std::vector<cv::Point2f> found;
  const cv::Size size(spec.cols, spec.rows);
  if (!cv::findChessboardCorners(mat, size, found, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_FAST_CHECK | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    return false;
  }
  cv::cornerSubPix(mat, found, cv::Size(11, 11), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.1));
  corners.clear();
  for (const cv::Point2f& p : found) corners.emplace_back(p.x, p.y);
  return static_cast<int>(corners.size()) == spec.cols * spec.rows;
}

struct AprilTagDetector::Impl {
  vpDetectorAprilTag detector{vpDetectorAprilTag::TAG_36h11};
  TargetSpec spec;
  bool shift = true;
};

AprilTagDetector::AprilTagDetector(const TargetSpec& spec, bool shift_half_pixel, double decimate, double quad_sigma)
    : impl_(std::make_unique<Impl>()) {
  if (spec.kind != TargetSpec::Kind::AprilTag && spec.kind != TargetSpec::Kind::AprilGrid) {
    throw InputError("AprilTagDetector: the target is not an AprilTag or an AprilGrid");
  }
  if (!(decimate >= 1.0)) throw InputError("AprilTagDetector: decimate must be >= 1");
  impl_->spec = spec;
  impl_->shift = shift_half_pixel;
  impl_->detector.setAprilTagQuadDecimate(static_cast<float>(decimate));
  impl_->detector.setAprilTagNbThreads(1);
  if (!(quad_sigma >= 0.0 && quad_sigma <= 10.0)) throw InputError("AprilTagDetector: quad_sigma must be 0..10 px");
  impl_->detector.setAprilTagQuadSigma(static_cast<float>(quad_sigma));
}

AprilTagDetector::~AprilTagDetector() = default;

std::vector<TagDetection> AprilTagDetector::detect(const vpImage<unsigned char>& image) {
  return detect(image, 0, 0, static_cast<int>(image.getWidth()), static_cast<int>(image.getHeight()));
}

void AprilTagDetector::setDecimate(double decimate) {
  if (!(decimate >= 1) || !std::isfinite(decimate)) throw InputError("AprilTagDetector: decimate must be >= 1, got " + std::to_string(decimate));
  impl_->detector.setAprilTagQuadDecimate(static_cast<float>(decimate));
}

std::vector<TagDetection> AprilTagDetector::detect(const vpImage<unsigned char>& image, int x0, int y0, int x1, int y1) {
  const int W = static_cast<int>(image.getWidth()), H = static_cast<int>(image.getHeight());
  // Region origin on a multiple of 8 px: the decimated grid and the thresholding tiles (4 decimated
  // pixels) fall where they fall in the whole image, so a region finds the same corners.
  x0 = std::clamp(x0 / 8 * 8, 0, W);
  y0 = std::clamp(y0 / 8 * 8, 0, H);
  x1 = std::clamp(x1, x0, W);
  y1 = std::clamp(y1, y0, H);
  if (x1 - x0 < 16 || y1 - y0 < 16) return {};
  vpImage<unsigned char> I(static_cast<unsigned>(y1 - y0), static_cast<unsigned>(x1 - x0));
  for (int r = y0; r < y1; ++r) std::copy(image[r] + x0, image[r] + x1, I[r - y0]);
  impl_->detector.detect(I);
  const std::vector<int> ids = impl_->detector.getTagsId();
  std::map<int, double> sizes;
  for (int id : ids) sizes[id] = impl_->spec.tag_size_m;
  const std::vector<std::vector<vpImagePoint>> corners = impl_->detector.getTagsCorners();
  const std::vector<std::vector<vpPoint>> points = impl_->detector.getTagsPoints3D(ids, sizes);
  std::vector<TagDetection> out;
  const double shift = impl_->shift ? -0.5 : 0.0;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    // A tag cut by the edge of the image (or of the region) can still decode with a corner moved onto
    // the edge, several px from the true one: drop tags with a corner within kEdgeMargin px of it.
    constexpr double kEdgeMargin = 3.0;
    bool cut = false;
    for (const vpImagePoint& c : corners[i]) {
      cut = cut || c.get_u() < kEdgeMargin || c.get_v() < kEdgeMargin || c.get_u() > (x1 - x0) - 1 - kEdgeMargin ||
            c.get_v() > (y1 - y0) - 1 - kEdgeMargin;
    }
    if (cut) continue;
    TagDetection d;
    d.id = ids[i];
    for (std::size_t k = 0; k < corners[i].size(); ++k) {
      d.corners.emplace_back(corners[i][k].get_u() + shift + x0, corners[i][k].get_v() + shift + y0);
      d.object.emplace_back(points[i][k].get_oX(), points[i][k].get_oY(), points[i][k].get_oZ());
    }
    out.push_back(d);
  }
  return out;
}

int aprilGridCorrespondences(const TargetSpec& grid, const std::vector<TagDetection>& detections, std::vector<Eigen::Vector3d>& object,
                             std::vector<Eigen::Vector2d>& pixels) {
  int tags = 0;
  for (const TagDetection& d : detections) {
    const std::vector<Eigen::Vector3d> corners = aprilGridTagCorners(grid, d.id);
    if (corners.empty() || d.corners.size() != 4) continue;
    object.insert(object.end(), corners.begin(), corners.end());
    pixels.insert(pixels.end(), d.corners.begin(), d.corners.end());
    ++tags;
  }
  return tags;
}

}  // namespace asv
