// SPDX-License-Identifier: GPL-2.0-or-later
#include "calibration/stereo_calibration.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/calib3d.hpp>
#include <sstream>

#include "geometry/error.h"
#include "geometry/units.h"
#include "numerics/least_squares.h"
#include "numerics/statistics.h"

namespace asv {
namespace {

/// The distortion coefficients (OpenCV's positions 0..7) a model solves for.
std::vector<int> activeCoefficients(const StereoCalibrationOptions& o) {
  switch (o.model) {
    case DistortionModel::None: return {};
    case DistortionModel::BrownConrady: return o.estimate_k3 ? std::vector<int>{0, 1, 2, 3, 4} : std::vector<int>{0, 1, 2, 3};
    case DistortionModel::Rational: return {0, 1, 2, 3, 4, 5, 6, 7};
    case DistortionModel::Paper: break;
  }
  throw InputError("stereo calibration: the lens model must be none, brown_conrady or rational (the paper's k is calibrated by Tsai's method)");
}

int cvFlags(const StereoCalibrationOptions& o) {
  if (o.model == DistortionModel::None) return cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST;
  if (o.model == DistortionModel::Rational) return cv::CALIB_RATIONAL_MODEL;
  return o.estimate_k3 ? 0 : cv::CALIB_FIX_K3;
}

CameraModel cameraFromCv(const cv::Mat& K, const cv::Mat& D, const StereoCalibrationOptions& o, int w, int h) {
  const std::vector<int> active = activeCoefficients(o);
  const double fx = K.at<double>(0, 0), fy = K.at<double>(1, 1);
  if (active.empty()) return CameraModel(fx, fy / fx, K.at<double>(0, 2), K.at<double>(1, 2), 0.0, w, h);
  Eigen::VectorXd c = Eigen::VectorXd::Zero(o.model == DistortionModel::Rational ? 8 : 5);
  for (const int i : active) c[i] = D.at<double>(i);
  return CameraModel(fx, fy / fx, K.at<double>(0, 2), K.at<double>(1, 2), LensDistortion(o.model, c), w, h);
}

std::vector<cv::Point3f> cvObject(const StereoView& v) {
  std::vector<cv::Point3f> out;
  out.reserve(v.object.size());
  for (const Eigen::Vector3d& p : v.object) out.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  return out;
}

std::vector<cv::Point2f> cvPixels(const std::vector<Eigen::Vector2d>& px) {
  std::vector<cv::Point2f> out;
  out.reserve(px.size());
  for (const Eigen::Vector2d& p : px) out.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  return out;
}

/// calibrateCamera on one camera's views (the start of the joint refinement); a view whose own RMS
/// is above 5x the median view's (and 1 px) - corners mismatched to the board - is left out and the
/// camera calibrated again without it.
CameraModel initialCamera(const std::vector<StereoView>& views, int camera, const StereoCalibrationOptions& o) {
  const std::optional<CameraModel>& given = camera == 1 ? o.camera1 : o.camera2;
  if (given) return *given;
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> pixels;
  for (const StereoView& v : views) {
    object.push_back(cvObject(v));
    pixels.push_back(cvPixels(camera == 1 ? v.pixels1 : v.pixels2));
  }
  const int w = camera == 1 ? o.width1 : o.width2, h = camera == 1 ? o.height1 : o.height2;
  cv::Mat K, D, sd_in, sd_ex, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  cv::calibrateCamera(object, pixels, cv::Size(w, h), K, D, rvecs, tvecs, sd_in, sd_ex, per_view, cvFlags(o));
  const std::vector<double> errors(per_view.begin<double>(), per_view.end<double>());
  const double limit = std::max(1.0, 5.0 * finiteQuantile(errors, 0.5));
  std::vector<std::vector<cv::Point3f>> object_kept;
  std::vector<std::vector<cv::Point2f>> pixels_kept;
  for (std::size_t i = 0; i < errors.size(); ++i) {
    if (errors[i] > limit) continue;
    object_kept.push_back(object[i]);
    pixels_kept.push_back(pixels[i]);
  }
  if (object_kept.size() < object.size() && object_kept.size() >= 3) {
    cv::calibrateCamera(object_kept, pixels_kept, cv::Size(w, h), K, D, rvecs, tvecs, cvFlags(o));
  }
  return cameraFromCv(K, D, o, w, h);
}

/// cMo from the undistorted rays (so any lens model, the paper's k included), by OpenCV's iterative PnP.
Pose poseFromPixels(const CameraModel& cam, const std::vector<Eigen::Vector3d>& object, const std::vector<Eigen::Vector2d>& pixels) {
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> rays;
  for (std::size_t i = 0; i < object.size(); ++i) {
    Eigen::Vector2d xn;
    if (!cam.tryUndistortToNormalized(pixels[i], xn)) continue;
    obj.emplace_back(object[i].x(), object[i].y(), object[i].z());
    rays.emplace_back(xn.x(), xn.y());
  }
  if (obj.size() < 4) throw DegenerateError("stereo calibration: fewer than 4 corners undistort in a view");
  cv::Mat rvec, tvec;
  cv::solvePnP(obj, rays, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
  return Pose(Quaternion::fromRotationVector({rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2)}),
              {tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)});
}

std::vector<Eigen::Vector2d> reordered(const std::vector<Eigen::Vector2d>& px, const std::vector<std::size_t>& order) {
  std::vector<Eigen::Vector2d> out(px.size());
  for (std::size_t i = 0; i < px.size(); ++i) out[i] = px[order[i]];
  return out;
}

double rotationDeg(const Pose& a, const Pose& b) { return distance(a, b).rotation_rad / kRadPerDeg; }

/// Two c2Mc1 agree within 5 deg and 20% of the baseline.
bool agree(const Pose& a, const Pose& b) {
  return rotationDeg(a, b) < 5.0 && (a.t - b.t).norm() < 0.2 * std::max(a.t.norm(), b.t.norm());
}

/// The quaternion mean (asv::meanRotation) and the arithmetic mean of translations.
Pose meanPose(const std::vector<Pose>& poses) {
  std::vector<Quaternion> qs;
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (const Pose& p : poses) {
    qs.push_back(p.q);
    t += p.t;
  }
  return Pose(meanRotation(qs), t / static_cast<double>(poses.size()));
}

/// The mean of the poses within 3 median deviations (at least 0.1 deg, 0.5 mm) of the first mean.
Pose robustMean(const std::vector<Pose>& poses) {
  const Pose first = meanPose(poses);
  std::vector<double> dr, dt;
  for (const Pose& p : poses) {
    dr.push_back(rotationDeg(p, first));
    dt.push_back((p.t - first.t).norm());
  }
  const double lim_r = std::max(0.1, 3.0 * finiteQuantile(dr, 0.5)), lim_t = std::max(5e-4, 3.0 * finiteQuantile(dt, 0.5));
  std::vector<Pose> kept;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (dr[i] <= lim_r && dt[i] <= lim_t) kept.push_back(poses[i]);
  }
  return kept.size() >= 2 ? meanPose(kept) : first;
}

/// Where each block of the refinement's parameters sits: [camera 1 | camera 2 | c2Mc1 | c1Mo_k...].
/// Cameras: fx, fy, u0, v0 and the active coefficients (none when given); poses: (dtheta, dt) on
/// the starting pose, c2Mc1 = Pose(exp(dtheta) q0, t0 + dt).
struct Layout {
  std::vector<int> active;
  bool free1 = true, free2 = true;
  int cam1 = 0, cam2 = 0, rig = 0, poses = 0, size = 0;
  int cameraSize() const { return 4 + static_cast<int>(active.size()); }
};

/// One camera as the refinement sees it: the fixed model, or the solved intrinsics on their own.
struct Intr {
  const CameraModel* fixed = nullptr;
  double fx = 0, fy = 0, u0 = 0, v0 = 0;
  std::array<double, 8> c{};
  bool project(const Eigen::Vector3d& P, Eigen::Vector2d& uv) const {
    if (fixed) return fixed->project(P, uv);
    if (!(P.z() > 0.0)) return false;
    const Eigen::Vector2d d = distortNormalized(c, {P.x() / P.z(), P.y() / P.z()});
    uv = {u0 + fx * d.x(), v0 + fy * d.y()};
    return true;
  }
};

struct Problem {
  const std::vector<StereoView>* views = nullptr;
  Layout L;
  CameraModel start1, start2;
  Pose rig0;
  std::vector<Pose> poses0;

  Intr intr(const Eigen::VectorXd& x, int camera) const {
    const bool free = camera == 1 ? L.free1 : L.free2;
    Intr out;
    if (!free) {
      out.fixed = camera == 1 ? &start1 : &start2;
      return out;
    }
    const int o = camera == 1 ? L.cam1 : L.cam2;
    out.fx = x[o]; out.fy = x[o + 1]; out.u0 = x[o + 2]; out.v0 = x[o + 3];
    for (std::size_t i = 0; i < L.active.size(); ++i) out.c[static_cast<std::size_t>(L.active[i])] = x[o + 4 + static_cast<int>(i)];
    return out;
  }
  static Pose at(const Eigen::VectorXd& x, int o, const Pose& base) {
    return Pose(Quaternion::fromRotationVector(x.segment<3>(o)) * base.q, base.t + x.segment<3>(o + 3));
  }
  Pose c1Mo(const Eigen::VectorXd& x, std::size_t k) const { return at(x, L.poses + 6 * static_cast<int>(k), poses0[k]); }
  Pose c2Mc1(const Eigen::VectorXd& x) const { return at(x, L.rig, rig0); }

  /// Pair k's residuals (measured - projected): camera 1's 2n, then camera 2's 2n. A point behind a
  /// camera gets a large constant (a wall, not a NaN).
  void pair(const Eigen::VectorXd& x, std::size_t k, double* r) const {
    const StereoView& v = (*views)[k];
    const Intr i1 = intr(x, 1), i2 = intr(x, 2);
    const Pose p1 = c1Mo(x, k), p2 = c2Mc1(x) * p1;
    const std::size_t n = v.object.size();
    for (std::size_t i = 0; i < n; ++i) {
      Eigen::Vector2d a, b;
      const bool ok1 = i1.project(p1.act(v.object[i]), a), ok2 = i2.project(p2.act(v.object[i]), b);
      const Eigen::Vector2d e1 = ok1 ? Eigen::Vector2d(v.pixels1[i] - a) : Eigen::Vector2d(1e4, 1e4);
      const Eigen::Vector2d e2 = ok2 ? Eigen::Vector2d(v.pixels2[i] - b) : Eigen::Vector2d(1e4, 1e4);
      r[2 * i] = e1.x(); r[2 * i + 1] = e1.y();
      r[2 * (n + i)] = e2.x(); r[2 * (n + i) + 1] = e2.y();
    }
  }
  std::vector<Eigen::Index> rowStarts() const {
    std::vector<Eigen::Index> s(views->size() + 1, 0);
    for (std::size_t k = 0; k < views->size(); ++k) s[k + 1] = s[k] + static_cast<Eigen::Index>(4 * (*views)[k].object.size());
    return s;
  }
  /// The residuals and, by central differences on each pair's own block only, their Jacobian.
  void evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd* J) const {
    const std::vector<Eigen::Index> rows = rowStarts();
    r.resize(rows.back());
    for (std::size_t k = 0; k < views->size(); ++k) pair(x, k, r.data() + rows[k]);
    if (!J) return;
    J->setZero(rows.back(), L.size);
    std::vector<int> cols(static_cast<std::size_t>(L.poses));
    std::iota(cols.begin(), cols.end(), 0);
    Eigen::VectorXd xp = x, rp, rm;
    for (std::size_t k = 0; k < views->size(); ++k) {
      const Eigen::Index m = rows[k + 1] - rows[k];
      rp.resize(m);
      rm.resize(m);
      std::vector<int> mine = cols;
      for (int c = 0; c < 6; ++c) mine.push_back(L.poses + 6 * static_cast<int>(k) + c);
      for (const int c : mine) {
        const double h = 1e-6 * std::max(1.0, std::abs(x[c]));
        xp[c] = x[c] + h;
        pair(xp, k, rp.data());
        xp[c] = x[c] - h;
        pair(xp, k, rm.data());
        xp[c] = x[c];
        J->block(rows[k], c, m, 1) = (rp - rm) / (2.0 * h);
      }
    }
  }
};

Problem makeProblem(const std::vector<StereoView>& views, const StereoCalibrationOptions& o, const CameraModel& c1,
                    const CameraModel& c2, const Pose& rig, const std::vector<Pose>& poses, Eigen::VectorXd& x0) {
  Problem p;
  p.views = &views;
  p.L.active = activeCoefficients(o);
  p.L.free1 = !o.camera1;
  p.L.free2 = !o.camera2;
  p.L.cam1 = 0;
  p.L.cam2 = p.L.free1 ? p.L.cameraSize() : 0;
  p.L.rig = p.L.cam2 + (p.L.free2 ? p.L.cameraSize() : 0);
  p.L.poses = p.L.rig + 6;
  p.L.size = p.L.poses + 6 * static_cast<int>(views.size());
  p.start1 = c1;
  p.start2 = c2;
  p.rig0 = rig;
  p.poses0 = poses;
  x0 = Eigen::VectorXd::Zero(p.L.size);
  const auto put = [&](const CameraModel& c, int off) {
    x0[off] = c.fx(); x0[off + 1] = c.fy(); x0[off + 2] = c.u0(); x0[off + 3] = c.v0();
    for (std::size_t i = 0; i < p.L.active.size(); ++i) x0[off + 4 + static_cast<int>(i)] = c.lens().all()[static_cast<std::size_t>(p.L.active[i])];
  };
  if (p.L.free1) put(c1, p.L.cam1);
  if (p.L.free2) put(c2, p.L.cam2);
  return p;
}

void validate(const std::vector<StereoView>& views, const StereoCalibrationOptions& o) {
  if (views.size() < 3) throw InputError("stereo calibration: " + std::to_string(views.size()) + " usable pairs (need at least 3)");
  if (o.width1 <= 0 || o.height1 <= 0 || o.width2 <= 0 || o.height2 <= 0) throw InputError("stereo calibration: both image sizes are required");
  for (const std::optional<CameraModel>* given : {&o.camera1, &o.camera2}) {
    const int w = given == &o.camera1 ? o.width1 : o.width2, h = given == &o.camera1 ? o.height1 : o.height2;
    if (*given && (*given)->width() > 0 && ((*given)->width() != w || (*given)->height() != h)) {
      throw InputError("stereo calibration: camera" + std::string(given == &o.camera1 ? "1" : "2") + " is for " + std::to_string((*given)->width()) +
                       "x" + std::to_string((*given)->height()) + " images, the images are " + std::to_string(w) + "x" + std::to_string(h));
    }
  }
  for (const StereoView& v : views) {
    if (v.object.size() != v.pixels1.size() || v.object.size() != v.pixels2.size() || v.object.size() < 6) {
      throw InputError("stereo calibration: pair " + v.label + " has " + std::to_string(v.object.size()) + " object points, " +
                       std::to_string(v.pixels1.size()) + " and " + std::to_string(v.pixels2.size()) + " pixels (need the same count, >= 6)");
    }
    for (const auto& order : v.alternative_orders2) {
      if (order.size() != v.object.size()) throw InputError("stereo calibration: pair " + v.label + ": an alternative order of the wrong size");
    }
  }
}

/// For each pair, the order of camera 2's corners whose eq-18 c2Mc1 agrees with most other pairs
/// (-1: none agrees with any other pair), and its c2Mc1.
struct OrderChoice {
  std::vector<int> order;  ///< 0 = as given, i = alternative_orders2[i - 1]
  std::vector<Pose> c2Mc1;
};

OrderChoice chooseOrders(const std::vector<StereoView>& views, const CameraModel& c1, const CameraModel& c2) {
  std::vector<std::vector<Pose>> candidates(views.size());
  for (std::size_t k = 0; k < views.size(); ++k) {
    const Pose p1 = poseFromPixels(c1, views[k].object, views[k].pixels1);
    candidates[k].push_back(poseFromPixels(c2, views[k].object, views[k].pixels2) * p1.inverse());
    for (const auto& order : views[k].alternative_orders2) {
      candidates[k].push_back(poseFromPixels(c2, views[k].object, reordered(views[k].pixels2, order)) * p1.inverse());
    }
  }
  OrderChoice out{std::vector<int>(views.size(), -1), std::vector<Pose>(views.size())};
  for (std::size_t k = 0; k < views.size(); ++k) {
    int best = -1, best_support = 0;
    for (std::size_t a = 0; a < candidates[k].size(); ++a) {
      int support = 0;
      for (std::size_t j = 0; j < views.size(); ++j) {
        if (j == k) continue;
        support += std::any_of(candidates[j].begin(), candidates[j].end(), [&](const Pose& p) { return agree(p, candidates[k][a]); });
      }
      if (support > best_support) {
        best = static_cast<int>(a);
        best_support = support;
      }
    }
    // Kept only when at least half the other pairs agree with it.
    if (best >= 0 && 2 * best_support >= static_cast<int>(views.size()) - 1) {
      out.order[k] = best;
      out.c2Mc1[k] = candidates[k][static_cast<std::size_t>(best)];
    }
  }
  return out;
}

IntrinsicsSigma intrinsicsSigma(const Eigen::MatrixXd& cov, int off, const std::vector<int>& active, DistortionModel model) {
  IntrinsicsSigma s;
  s.distortion = Eigen::VectorXd::Zero(model == DistortionModel::Rational ? 8 : model == DistortionModel::BrownConrady ? 5 : 0);
  if (off < 0) return s;
  s.fx = std::sqrt(cov(off, off));
  s.fy = std::sqrt(cov(off + 1, off + 1));
  s.u0 = std::sqrt(cov(off + 2, off + 2));
  s.v0 = std::sqrt(cov(off + 3, off + 3));
  for (std::size_t i = 0; i < active.size(); ++i) {
    const int c = off + 4 + static_cast<int>(i);
    s.distortion[active[i]] = std::sqrt(cov(c, c));
  }
  return s;
}

/// 1 sigma from the Gauss-Newton covariance sigma^2 (J^T J)^-1, sigma^2 = |r|^2 / (m - n).
StereoUncertainty uncertainty(const Problem& p, const Eigen::VectorXd& x, const Pose& c2Mc1, DistortionModel model) {
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  p.evaluate(x, r, &J);
  const double dof = static_cast<double>(r.size() - x.size());
  const double sigma2 = r.squaredNorm() / std::max(1.0, dof);
  const Eigen::MatrixXd JtJ = J.transpose() * J;
  const Eigen::MatrixXd cov = sigma2 * JtJ.ldlt().solve(Eigen::MatrixXd::Identity(JtJ.rows(), JtJ.cols()));
  StereoUncertainty u;
  const int o = p.L.rig;
  for (int i = 0; i < 3; ++i) {
    u.rotation_deg[i] = std::sqrt(cov(o + i, o + i)) / kRadPerDeg;
    u.translation_mm[i] = std::sqrt(cov(o + 3 + i, o + 3 + i)) * 1e3;
  }
  const Eigen::Vector3d dir = c2Mc1.t.normalized();  // d|t| / dt
  u.baseline_mm = std::sqrt(dir.dot(cov.block<3, 3>(o + 3, o + 3) * dir)) * 1e3;
  u.camera1 = intrinsicsSigma(cov, p.L.free1 ? p.L.cam1 : -1, p.L.active, model);
  u.camera2 = intrinsicsSigma(cov, p.L.free2 ? p.L.cam2 : -1, p.L.active, model);
  return u;
}

CameraModel solvedCamera(const Problem& p, const Eigen::VectorXd& x, int camera, const StereoCalibrationOptions& o) {
  const CameraModel& start = camera == 1 ? p.start1 : p.start2;
  if (!(camera == 1 ? p.L.free1 : p.L.free2)) return start;
  const Intr i = p.intr(x, camera);
  const int w = camera == 1 ? o.width1 : o.width2, h = camera == 1 ? o.height1 : o.height2;
  if (o.model == DistortionModel::None) return CameraModel(i.fx, i.fy / i.fx, i.u0, i.v0, 0.0, w, h);
  Eigen::VectorXd c(o.model == DistortionModel::Rational ? 8 : 5);
  for (Eigen::Index k = 0; k < c.size(); ++k) c[k] = i.c[static_cast<std::size_t>(k)];
  return CameraModel(i.fx, i.fy / i.fx, i.u0, i.v0, LensDistortion(o.model, c), w, h);
}

double sumOfSquares(const double* r, std::size_t n) {
  double s = 0;
  for (std::size_t i = 0; i < n; ++i) s += r[i] * r[i];
  return s;
}

void fillPairs(const Problem& p, const Eigen::VectorXd& x, const std::vector<StereoView>& used, StereoCalibration& out, double ratio) {
  Eigen::VectorXd r;
  p.evaluate(x, r, nullptr);
  const std::vector<Eigen::Index> rows = p.rowStarts();
  std::vector<double> all;
  double s1 = 0, s2 = 0;
  std::size_t points = 0;
  for (std::size_t k = 0; k < used.size(); ++k) {
    StereoPairResult& pr = out.pairs[k];
    const std::size_t n = used[k].object.size();
    const double* b = r.data() + rows[k];
    const double e1 = sumOfSquares(b, 2 * n), e2 = sumOfSquares(b + 2 * n, 2 * n);
    pr.c1Mo = p.c1Mo(x, k);
    pr.rms1_px = std::sqrt(e1 / static_cast<double>(n));  // per point: sqrt(mean |e|^2)
    pr.rms2_px = std::sqrt(e2 / static_cast<double>(n));
    pr.rms_px = std::sqrt((e1 + e2) / static_cast<double>(2 * n));
    for (std::size_t i = 0; i < n; ++i) {
      pr.residuals1.emplace_back(b[2 * i], b[2 * i + 1]);
      pr.residuals2.emplace_back(b[2 * (n + i)], b[2 * (n + i) + 1]);
    }
    all.push_back(pr.rms_px);
    s1 += e1;
    s2 += e2;
    points += n;
  }
  const double median = finiteQuantile(all, 0.5);
  for (StereoPairResult& pr : out.pairs) pr.outlier = pr.rms_px > ratio * median;
  out.rms1_px = std::sqrt(s1 / static_cast<double>(points));
  out.rms2_px = std::sqrt(s2 / static_cast<double>(points));
  out.rms_px = std::sqrt((s1 + s2) / static_cast<double>(2 * points));
}

/// The pairs calibrateStereo keeps, camera 2's corners in the chosen order.
std::vector<StereoView> applyOrders(const std::vector<StereoView>& views, const OrderChoice& choice, StereoCalibration& out,
                                    std::vector<Pose>& eq18) {
  std::vector<StereoView> used;
  for (std::size_t k = 0; k < views.size(); ++k) {
    if (choice.order[k] < 0) {
      out.refused.push_back({views[k].index, views[k].label,
                             "its c2Mc1 (eq 18) agrees with fewer than half the other pairs in every corner order: mismatched corners or a moved rig"});
      continue;
    }
    StereoView v = views[k];
    if (choice.order[k] > 0) v.pixels2 = reordered(v.pixels2, v.alternative_orders2[static_cast<std::size_t>(choice.order[k] - 1)]);
    v.alternative_orders2.clear();
    used.push_back(v);
    eq18.push_back(choice.c2Mc1[k]);
    StereoPairResult pr;
    pr.index = v.index;
    pr.label = v.label;
    pr.order = choice.order[k];
    pr.c2Mc1_eq18 = choice.c2Mc1[k];
    out.pairs.push_back(pr);
  }
  return used;
}
}  // namespace

StereoCalibration calibrateStereo(const std::vector<StereoView>& views, const StereoCalibrationOptions& options) {
  validate(views, options);
  StereoCalibration out;
  const CameraModel c1 = initialCamera(views, 1, options), c2 = initialCamera(views, 2, options);
  std::vector<Pose> eq18;
  const std::vector<StereoView> used = applyOrders(views, chooseOrders(views, c1, c2), out, eq18);
  if (used.size() < 3) {
    throw DegenerateError("stereo calibration: only " + std::to_string(used.size()) + " of " + std::to_string(views.size()) +
                          " pairs agree on c2Mc1 (need 3); are the corners of both cameras in the same order?");
  }
  // Intrinsics again on the pairs kept (a refused pair may be a bad detection), then eq 18.
  const CameraModel s1 = used.size() == views.size() ? c1 : initialCamera(used, 1, options);
  const CameraModel s2 = used.size() == views.size() ? c2 : initialCamera(used, 2, options);
  out.c2Mc1_initial = robustMean(eq18);
  std::vector<Pose> poses;
  for (std::size_t k = 0; k < used.size(); ++k) {
    poses.push_back(poseFromPixels(s1, used[k].object, used[k].pixels1));
    out.pairs[k].eq18_rotation_deg = rotationDeg(eq18[k], out.c2Mc1_initial);
    out.pairs[k].eq18_translation_mm = (eq18[k].t - out.c2Mc1_initial.t).norm() * 1e3;
  }
  Eigen::VectorXd x0;
  const Problem p = makeProblem(used, options, s1, s2, out.c2Mc1_initial, poses, x0);
  const auto f = [&p](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd* J) { p.evaluate(x, r, J); };
  LmOptions lm;
  lm.max_iterations = options.max_iterations;
  lm.relative_tolerance = 1e-12;
  const LmResult fit = levenbergMarquardt(f, x0, true, lm);
  out.iterations = fit.iterations;
  out.converged = fit.converged;
  std::size_t points = 0;
  for (const StereoView& v : used) points += 2 * v.object.size();
  out.initial_rms_px = std::sqrt(2.0 * fit.initial_cost / static_cast<double>(points));
  out.camera1 = solvedCamera(p, fit.x, 1, options);
  out.camera2 = solvedCamera(p, fit.x, 2, options);
  out.c2Mc1 = p.c2Mc1(fit.x);
  fillPairs(p, fit.x, used, out, options.outlier_ratio);
  out.uncertainty = uncertainty(p, fit.x, out.c2Mc1, options.model);
  return out;
}

std::vector<StereoView> viewsAsUsed(const std::vector<StereoView>& views, const StereoCalibration& calibration) {
  std::vector<StereoView> used;
  for (const StereoPairResult& pr : calibration.pairs) {
    const auto it = std::find_if(views.begin(), views.end(), [&](const StereoView& v) { return v.index == pr.index && v.label == pr.label; });
    if (it == views.end()) throw InputError("viewsAsUsed: pair " + pr.label + " is not among the views");
    StereoView v = *it;
    if (pr.order > 0) v.pixels2 = reordered(v.pixels2, v.alternative_orders2.at(static_cast<std::size_t>(pr.order - 1)));
    v.alternative_orders2.clear();
    used.push_back(v);
  }
  return used;
}

OpenCvStereoCalibration openCvStereoCalibrate(const std::vector<StereoView>& views, const StereoCalibrationOptions& options) {
  validate(views, options);
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> px1, px2;
  for (const StereoView& v : views) {
    object.push_back(cvObject(v));
    px1.push_back(cvPixels(v.pixels1));
    px2.push_back(cvPixels(v.pixels2));
  }
  const auto toCv = [](const CameraModel& c, cv::Mat& K, cv::Mat& D) {
    K = (cv::Mat_<double>(3, 3) << c.fx(), 0, c.u0(), 0, c.fy(), c.v0(), 0, 0, 1);
    const Eigen::VectorXd d = c.hasLens() ? c.lens().coefficients() : Eigen::VectorXd::Zero(5);
    D = cv::Mat(1, static_cast<int>(d.size()), CV_64F);
    for (int i = 0; i < D.cols; ++i) D.at<double>(i) = d[i];
  };
  cv::Mat K1, D1, K2, D2, R, T, E, F;
  toCv(initialCamera(views, 1, options), K1, D1);
  toCv(initialCamera(views, 2, options), K2, D2);
  if ((options.camera1 && options.camera1->distortionModel() == DistortionModel::Paper) ||
      (options.camera2 && options.camera2->distortionModel() == DistortionModel::Paper)) {
    throw InputError("OpenCV's stereoCalibrate cannot hold the paper's radial k");
  }
  const int fixed = options.camera1 || options.camera2 ? cv::CALIB_FIX_INTRINSIC : cv::CALIB_USE_INTRINSIC_GUESS;
  OpenCvStereoCalibration out;
  out.rms_px = cv::stereoCalibrate(object, px1, px2, K1, D1, K2, D2, cv::Size(options.width1, options.height1), R, T, E, F,
                                   fixed | cvFlags(options));
  out.camera1 = cameraFromCv(K1, D1, options, options.width1, options.height1);
  out.camera2 = cameraFromCv(K2, D2, options, options.width2, options.height2);
  Eigen::Matrix3d Re;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Re(i, j) = R.at<double>(i, j);
  out.c2Mc1 = Pose(Quaternion::fromRotationMatrix(Re), {T.at<double>(0), T.at<double>(1), T.at<double>(2)});
  return out;
}

}  // namespace asv
