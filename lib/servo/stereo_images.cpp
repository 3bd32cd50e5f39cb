// SPDX-License-Identifier: GPL-2.0-or-later
#include "servo/stereo_images.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <visp3/io/vpImageIo.h>

#include "geometry/error.h"
#include "io/indexed_files.h"
#include "io/quiet_stdout.h"

namespace asv {
namespace {

/// The corner finder of one target, the AprilTag detector (costly to make) made once.
class CornerFinder {
 public:
  CornerFinder(const TargetSpec& spec, ChessboardCorners method) : spec_(spec), method_(method) {
    if (spec.kind == TargetSpec::Kind::AprilTag) {
      throw InputError("a single AprilTag has 4 corners, too few to calibrate a stereo pair: use a chessboard or an aprilgrid");
    }
    if (spec.kind == TargetSpec::Kind::AprilGrid) tags_ = std::make_unique<AprilTagDetector>(spec, true);
  }
  bool find(const vpImage<unsigned char>& image, std::vector<Eigen::Vector3d>& object, std::vector<Eigen::Vector2d>& pixels) {
    object.clear();
    pixels.clear();
    if (spec_.kind == TargetSpec::Kind::Chessboard) {
      if (!detectChessboard(image, spec_, pixels, method_)) return false;
      object = chessboardPoints(spec_);
      return true;
    }
    return aprilGridCorrespondences(spec_, tags_->detect(image), object, pixels) >= 2;
  }
  /// The target in both images of a pair, its points seen by both in `v` (camera 1's order). Which
  /// image it was not found in: 0 none, 1 the left, 2 the right, 3 both.
  int findPair(const vpImage<unsigned char>& I1, const vpImage<unsigned char>& I2, StereoView& v);

 private:
  TargetSpec spec_;
  ChessboardCorners method_;
  std::unique_ptr<AprilTagDetector> tags_;
};

/// Reads a gray image; false (nothing thrown) when the file cannot be decoded.
bool readGray(const std::string& file, vpImage<unsigned char>& image) {
  try {
    const io::QuietStdout quiet;
    vpImageIo::read(image, file);
  } catch (const std::exception&) {
    return false;
  }
  return image.getWidth() > 0 && image.getHeight() > 0;
}

/// The points both cameras saw (an AprilGrid's tags seen in both), camera 1's order.
void commonPoints(const std::vector<Eigen::Vector3d>& o1, const std::vector<Eigen::Vector2d>& p1, const std::vector<Eigen::Vector3d>& o2,
                  const std::vector<Eigen::Vector2d>& p2, StereoView& v) {
  for (std::size_t i = 0; i < o1.size(); ++i) {
    for (std::size_t j = 0; j < o2.size(); ++j) {
      if ((o1[i] - o2[j]).norm() > 1e-12) continue;
      v.object.push_back(o1[i]);
      v.pixels1.push_back(p1[i]);
      v.pixels2.push_back(p2[j]);
      break;
    }
  }
}

int CornerFinder::findPair(const vpImage<unsigned char>& I1, const vpImage<unsigned char>& I2, StereoView& v) {
  std::vector<Eigen::Vector3d> o1, o2;
  std::vector<Eigen::Vector2d> p1, p2;
  const bool f1 = find(I1, o1, p1), f2 = find(I2, o2, p2);
  if (f1 && f2) commonPoints(o1, p1, o2, p2, v);
  return (f1 ? 0 : 1) | (f2 ? 0 : 2);
}

/// Each camera's images must share one size; the first fixes it.
void checkSize(const vpImage<unsigned char>& I, const std::string& file, int& w, int& h, const char* camera) {
  const int iw = static_cast<int>(I.getWidth()), ih = static_cast<int>(I.getHeight());
  if (w == 0) {
    w = iw;
    h = ih;
  } else if (iw != w || ih != h) {
    throw InputError(file + ": " + std::to_string(iw) + "x" + std::to_string(ih) + " pixels, but the " + camera + " camera's first image is " +
                     std::to_string(w) + "x" + std::to_string(h) + " (all images of a camera must have one size)");
  }
}

}  // namespace

StereoCalibrationOptions stereoOptionsFor(const StereoImageSet& set) {
  StereoCalibrationOptions o;
  o.width1 = set.width1;
  o.height1 = set.height1;
  o.width2 = set.width2;
  o.height2 = set.height2;
  return o;
}

std::vector<std::vector<std::size_t>> symmetricOrders(const TargetSpec& spec) {
  if (spec.kind != TargetSpec::Kind::Chessboard) return {};
  const std::size_t n = static_cast<std::size_t>(spec.cols) * static_cast<std::size_t>(spec.rows);
  std::vector<std::vector<std::size_t>> out(1, std::vector<std::size_t>(n));
  for (std::size_t i = 0; i < n; ++i) out[0][i] = n - 1 - i;  // 180 deg: (r, c) -> (R-1-r, C-1-c)
  if (spec.cols == spec.rows) {
    const auto m = static_cast<std::size_t>(spec.cols);
    std::vector<std::size_t> a(n), b(n);
    for (std::size_t r = 0; r < m; ++r) {
      for (std::size_t c = 0; c < m; ++c) {
        a[r * m + c] = c * m + (m - 1 - r);  // +90 deg
        b[r * m + c] = (m - 1 - c) * m + r;  // -90 deg
      }
    }
    out.push_back(a);
    out.push_back(b);
  }
  return out;
}

StereoImageSet loadStereoPairs(const std::string& left_pattern, const std::string& right_pattern, const TargetSpec& spec,
                               ChessboardCorners method) {
  const std::map<int, std::string> left = io::expandIndexedPattern(left_pattern), right = io::expandIndexedPattern(right_pattern);
  if (left.empty()) throw InputError("--left '" + left_pattern + "' matches no file");
  if (right.empty()) throw InputError("--right '" + right_pattern + "' matches no file");
  CornerFinder finder(spec, method);
  StereoImageSet out;
  const int first = std::min(left.begin()->first, right.begin()->first), last = std::max(left.rbegin()->first, right.rbegin()->first);
  for (int i = first; i <= last; ++i) {
    const auto l = left.find(i), r = right.find(i);
    const std::string label = (l != left.end() ? std::filesystem::path(l->second).filename().string() : "-") + " / " +
                              (r != right.end() ? std::filesystem::path(r->second).filename().string() : "-");
    if (l == left.end() || r == right.end()) {
      out.skipped.push_back({i, label, l == left.end() && r == right.end() ? "no file for this index" : std::string("no ") + (l == left.end() ? "left" : "right") + " image"});
      continue;
    }
    vpImage<unsigned char> I1, I2;
    if (!readGray(l->second, I1) || !readGray(r->second, I2)) {
      out.skipped.push_back({i, label, "unreadable image: " + (I1.getWidth() == 0 ? l->second : r->second)});
      continue;
    }
    checkSize(I1, l->second, out.width1, out.height1, "left");
    checkSize(I2, r->second, out.width2, out.height2, "right");
    StereoView v;
    v.index = i;
    v.label = label;
    const int missing = finder.findPair(I1, I2, v);
    if (missing != 0) {
      out.skipped.push_back({i, label, missing == 3 ? "target not found in either image" : std::string("target seen whole only in the ") + (missing == 2 ? "left" : "right") + " image"});
      continue;
    }
    if (v.object.size() < 6) {
      out.skipped.push_back({i, label, std::to_string(v.object.size()) + " corners seen in both images (need 6)"});
      continue;
    }
    v.alternative_orders2 = symmetricOrders(spec);
    out.views.push_back(std::move(v));
  }
  // No pair read had the target in either image: say so, with what the target's text counts.
  const auto count = [&](const char* prefix) {
    return std::count_if(out.skipped.begin(), out.skipped.end(), [&](const PairNote& n) { return n.reason.rfind(prefix, 0) == 0; });
  };
  const auto not_found = count("target not found in either image"), seen_once = count("target seen whole only") + count("corners seen");
  if (out.views.empty() && not_found > 0 && seen_once == 0) {
    throw DegenerateError("the target was found in none of the " + std::to_string(not_found) + " pairs read" + targetNotFoundHint(spec));
  }
  return out;
}

double targetEdge(const TargetSpec& spec) { return spec.kind == TargetSpec::Kind::Chessboard ? spec.square_m : spec.tag_size_m; }

BoardErrors boardErrors(const std::vector<Eigen::Vector3d>& object, const std::vector<Eigen::Vector3d>& points, double edge_m) {
  BoardErrors e;
  double sum = 0;
  for (std::size_t i = 0; i < object.size(); ++i) {
    for (std::size_t j = i + 1; j < object.size(); ++j) {
      if (std::abs((object[i] - object[j]).norm() - edge_m) > 1e-6 * edge_m || !points[i].allFinite() || !points[j].allFinite()) continue;
      const double d = (points[i] - points[j]).norm() - edge_m;
      sum += d * d;
      ++e.edges;
    }
  }
  e.square_edge_rms_mm = e.edges ? std::sqrt(sum / static_cast<double>(e.edges)) * 1e3 : NAN;
  std::vector<Eigen::Vector3d> ok;
  for (const Eigen::Vector3d& p : points) {
    if (p.allFinite()) ok.push_back(p);
  }
  if (ok.size() < 3) {
    e.planarity_rms_mm = NAN;
    return e;
  }
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : ok) c += p;
  c /= static_cast<double>(ok.size());
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : ok) S += (p - c) * (p - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
  e.planarity_rms_mm = std::sqrt(std::max(0.0, es.eigenvalues()[0]) / static_cast<double>(ok.size())) * 1e3;
  return e;
}

std::vector<Eigen::Vector3d> reconstructCorners(const StereoRig& rig, const StereoView& view, StereoMethod method,
                                                std::vector<PointStatus>* status) {
  std::vector<Eigen::Vector3d> out;
  if (status) status->clear();
  for (std::size_t i = 0; i < view.object.size(); ++i) {
    const StereoPoint p = reconstruct(rig, view.pixels1[i], view.pixels2[i], {method});
    if (status) status->push_back(p.status);
    out.push_back(p.status == PointStatus::Ok || p.status == PointStatus::NearSingular ? p.P_c1 : Eigen::Vector3d::Constant(NAN));
  }
  return out;
}

std::vector<HeldOutPair> crossValidateStereo(const std::vector<StereoView>& used, const StereoCalibrationOptions& options, double edge_m,
                                             bool opencv) {
  std::vector<HeldOutPair> out;
  for (std::size_t k = 0; k < used.size(); ++k) {
    std::vector<StereoView> rest;
    for (std::size_t j = 0; j < used.size(); ++j) {
      if (j != k) rest.push_back(used[j]);
    }
    HeldOutPair h;
    h.index = used[k].index;
    h.label = used[k].label;
    const StereoCalibration c = calibrateStereo(rest, options);
    const StereoRig rig(c.camera1, c.camera2, c.c2Mc1);
    h.object = used[k].object;
    h.points_m = reconstructCorners(rig, used[k]);
    h.asv = boardErrors(h.object, h.points_m, edge_m);
    h.asv_baseline_mm = c.c2Mc1.t.norm() * 1e3;
    if (opencv) {
      const OpenCvStereoCalibration o = openCvStereoCalibrate(viewsAsUsed(rest, c), options);
      const StereoRig orig(o.camera1, o.camera2, o.c2Mc1);
      h.opencv = boardErrors(used[k].object, reconstructCorners(orig, used[k]), edge_m);
      h.opencv_baseline_mm = o.c2Mc1.t.norm() * 1e3;
    }
    out.push_back(h);
  }
  return out;
}

namespace {
/// Camera 2's corners put in camera 1's order: of the orders the target allows, the one whose
/// points need the smallest correction onto the rig's epipolar geometry (optimal triangulation).
bool matchOrder(const StereoRig& rig, StereoView& v, const TargetSpec& spec) {
  std::vector<std::vector<std::size_t>> orders = symmetricOrders(spec);
  std::vector<std::size_t> identity(v.object.size());
  for (std::size_t i = 0; i < identity.size(); ++i) identity[i] = i;
  orders.insert(orders.begin(), identity);
  double best = INFINITY;
  std::size_t chosen = 0;
  for (std::size_t o = 0; o < orders.size(); ++o) {
    double sum = 0;
    for (std::size_t i = 0; i < v.object.size(); ++i) {
      const StereoPoint p = reconstruct(rig, v.pixels1[i], v.pixels2[orders[o][i]], {StereoMethod::Optimal});
      sum += std::isfinite(p.reprojection_px.squaredNorm()) ? p.reprojection_px.squaredNorm() : 1e12;
    }
    if (sum < best) {
      best = sum;
      chosen = o;
    }
  }
  std::vector<Eigen::Vector2d> px(v.pixels2.size());
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = v.pixels2[orders[chosen][i]];
  v.pixels2 = px;
  return chosen != 0;
}

void readImageFor(const std::string& file, const CameraModel& cam, const char* which, vpImage<unsigned char>& I) {
  if (!readGray(file, I)) throw InputError(file + ": cannot read the " + std::string(which) + " image (missing or not an image)");
  if (cam.width() > 0 && (static_cast<int>(I.getWidth()) != cam.width() || static_cast<int>(I.getHeight()) != cam.height())) {
    throw InputError(file + ": " + std::to_string(I.getWidth()) + "x" + std::to_string(I.getHeight()) + " pixels, but the rig's " + which +
                     " camera is calibrated for " + std::to_string(cam.width()) + "x" + std::to_string(cam.height()));
  }
}
}  // namespace

ImagePairReconstruction reconstructImagePair(const StereoRig& rig, const std::string& left_image, const std::string& right_image,
                                             const TargetSpec& spec, ChessboardCorners method, StereoMethod stereo_method) {
  vpImage<unsigned char> I1, I2;
  readImageFor(left_image, rig.camera1(), "left (camera 1)", I1);
  readImageFor(right_image, rig.camera2(), "right (camera 2)", I2);
  ImagePairReconstruction out;
  out.view.label = left_image + " / " + right_image;
  const int missing = CornerFinder(spec, method).findPair(I1, I2, out.view);
  if (missing != 0) {
    throw DegenerateError(std::string("the target was not found whole in the ") + (missing & 1 ? left_image : right_image) + targetNotFoundHint(spec));
  }
  if (out.view.object.size() < 3) throw DegenerateError("fewer than 3 target points are seen in both images");
  if (spec.kind == TargetSpec::Kind::Chessboard) out.reordered = matchOrder(rig, out.view, spec);
  out.points_m = reconstructCorners(rig, out.view, stereo_method, &out.status);
  out.errors = boardErrors(out.view.object, out.points_m, targetEdge(spec));
  return out;
}

}  // namespace asv
