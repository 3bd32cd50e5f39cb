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

TargetPose estimateTargetPose(const std::vector<Eigen::Vector3d>& object, const std::vector<Eigen::Vector2d>& pixels,
                              const CameraModel& cam) {
  if (!cam.hasLens()) return estimateTargetPose(object, pixels, cam.toVisp());
  std::vector<Eigen::Vector2d> rays;
  rays.reserve(pixels.size());
  for (const Eigen::Vector2d& p : pixels) rays.push_back(p.allFinite() ? cam.undistortToNormalized(p) : p);
  TargetPose out = estimateTargetPose(object, rays, vpCameraParameters(1.0, 1.0, 0.0, 0.0));
  double sum = 0;
  for (std::size_t i = 0; i < object.size(); ++i) {
    Eigen::Vector2d uv;
    if (!cam.project(out.cMo.act(object[i]), uv)) throw DegenerateError("target pose: point " + std::to_string(i) + " projects outside the lens model");
    sum += (uv - pixels[i]).squaredNorm();
  }
  out.reprojection_rms_px = std::sqrt(sum / static_cast<double>(object.size()));
  return out;
}

}  // namespace asv
