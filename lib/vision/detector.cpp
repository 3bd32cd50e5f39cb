// SPDX-License-Identifier: GPL-2.0-or-later
#include "vision/detector.h"

#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <visp3/core/vpImageConvert.h>
#include <visp3/core/vpPoint.h>
#include <visp3/detection/vpDetectorAprilTag.h>

#include "geometry/error.h"

namespace asv {

namespace {
/// cornerSubPix with the largest window that keeps clear of the neighbouring corners: a half-size
/// of a third of the shortest side between neighbouring corners in this image (2 .. 11 px). A
/// fixed 11 (a 23 px window) reaches into the next corners of a board seen small or obliquely.
void refineScaled(const cv::Mat& mat, const TargetSpec& spec, std::vector<cv::Point2f>& found) {
  double shortest = 1e9;
  const auto at = [&](int r, int c) { return found[static_cast<std::size_t>(r) * static_cast<std::size_t>(spec.cols) + static_cast<std::size_t>(c)]; };
  for (int r = 0; r < spec.rows; ++r) {
    for (int c = 0; c < spec.cols; ++c) {
      if (c + 1 < spec.cols) shortest = std::min(shortest, static_cast<double>(cv::norm(at(r, c) - at(r, c + 1))));
      if (r + 1 < spec.rows) shortest = std::min(shortest, static_cast<double>(cv::norm(at(r, c) - at(r + 1, c))));
    }
  }
  const int half = std::clamp(static_cast<int>(shortest / 3.0), 2, 11);
  cv::cornerSubPix(mat, found, cv::Size(half, half), cv::Size(-1, -1), cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
}
}  // namespace

ChessboardCorners parseChessboardCorners(const std::string& name) {
  if (name == "classic") return ChessboardCorners::Classic;
  if (name == "sb") return ChessboardCorners::SectorBased;
  throw InputError("unknown chessboard corner detector '" + name + "' (expected classic or sb)");
}

bool detectChessboard(const vpImage<unsigned char>& image, const TargetSpec& spec, std::vector<Eigen::Vector2d>& corners,
                      ChessboardCorners method) {
  if (spec.kind != TargetSpec::Kind::Chessboard) throw InputError("detectChessboard: the target is not a chessboard");
  cv::Mat mat;
  vpImageConvert::convert(image, mat);
  std::vector<cv::Point2f> found;
  const cv::Size size(spec.cols, spec.rows);
  const int classic_flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_FAST_CHECK | cv::CALIB_CB_NORMALIZE_IMAGE;
  if (method == ChessboardCorners::SectorBased) {
    // The sector-based detector, else the classic one; either way the scaled refinement.
    if (!cv::findChessboardCornersSB(mat, size, found, cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY) &&
        !cv::findChessboardCorners(mat, size, found, classic_flags)) {
      return false;
    }
    if (static_cast<int>(found.size()) != spec.cols * spec.rows) return false;
    refineScaled(mat, spec, found);
  } else {
    if (!cv::findChessboardCorners(mat, size, found, classic_flags)) return false;
    cv::cornerSubPix(mat, found, cv::Size(11, 11), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.1));
  }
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

namespace {
// The projective map of the unit square's corners (0,0), (1,0), (1,1), (0,1) onto the quad `c`.
bool squareToQuad(const std::vector<Eigen::Vector2d>& c, Eigen::Matrix3d& H) {
  Eigen::Matrix<double, 8, 8> A = Eigen::Matrix<double, 8, 8>::Zero();
  Eigen::Matrix<double, 8, 1> b;
  const double uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (int k = 0; k < 4; ++k) {
    const double u = uv[k][0], v = uv[k][1], x = c[static_cast<std::size_t>(k)].x(), y = c[static_cast<std::size_t>(k)].y();
    const Eigen::Index r = 2 * static_cast<Eigen::Index>(k);
    A.row(r) << u, v, 1, 0, 0, 0, -u * x, -v * x;
    A.row(r + 1) << 0, 0, 0, u, v, 1, -u * y, -v * y;
    b(r) = x;
    b(r + 1) = y;
  }
  const Eigen::ColPivHouseholderQR<Eigen::Matrix<double, 8, 8>> qr(A);
  if (qr.rank() < 8) return false;
  const Eigen::Matrix<double, 8, 1> h = qr.solve(b);
  H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1;
  return H.allFinite();
}
}  // namespace

bool addAprilTagReads(PixelMask& mask, const std::vector<Eigen::Vector2d>& corners, int dec, double slack_px) {
  if (corners.size() != 4) throw InputError("addAprilTagReads: a quad has 4 corners, got " + std::to_string(corners.size()));
  if (dec < 1) throw InputError("addAprilTagReads: the decimation must be >= 1, got " + std::to_string(dec));
  if (!(slack_px >= 0) || !std::isfinite(slack_px)) throw InputError("addAprilTagReads: the slack must be >= 0 px");
  for (const Eigen::Vector2d& c : corners)
    if (!c.allFinite()) return false;
  // The refinement reads up to dec + 2 px (and 1 of truncation) either side of the unrefined edge,
  // which lies within dec + 1 px of the refined one (each sample's offset is a weighted mean over
  // +-(dec + 1)), which lies within the slack of the predicted one.
  const double w = 2.0 * dec + 4 + slack_px;
  for (std::size_t e = 0; e < 4; ++e) {
    const Eigen::Vector2d& a = corners[e];
    const Eigen::Vector2d& b = corners[(e + 1) % 4];
    const double len = (b - a).norm();
    if (!(len > 1)) return false;
    const Eigen::Vector2d u = (b - a) / len, n(-u.y(), u.x());
    mask.addConvex({a - w * u - w * n, b + w * u - w * n, b + w * u + w * n, a - w * u + w * n});
  }
  Eigen::Matrix3d H;
  if (!squareToQuad(corners, H)) return false;
  const double rc = slack_px + 2.0;  // the bilinear read's 2 x 2 pixels about a point within the slack, and 1 px more
  for (int i = -1; i <= 8; ++i) {
    for (int j = -1; j <= 8; ++j) {
      const Eigen::Vector3d p = H * Eigen::Vector3d((i + 0.5) / 8.0, (j + 0.5) / 8.0, 1.0);
      if (!(p.z() > 0)) return false;
      const double px = p.x() / p.z(), py = p.y() / p.z();
      if (!(std::abs(px) < 1e6 && std::abs(py) < 1e6)) return false;
      mask.addRect(static_cast<int>(std::floor(px - rc)), static_cast<int>(std::floor(py - rc)), static_cast<int>(std::ceil(px + rc)) + 1,
                   static_cast<int>(std::ceil(py + rc)) + 1);
    }
  }
  return true;
}

}  // namespace asv
