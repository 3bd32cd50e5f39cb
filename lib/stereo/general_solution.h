// SPDX-License-Identifier: GPL-2.0-or-later
// The general active-stereo solution (docs/math.md §5, eq 19-21) for two non-parallel cameras with
// different focal lengths, its singularity measure, and the methods that go beyond the paper.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "camera/camera_model.h"
#include "geometry/pose.h"

namespace asv {

/// How the depth along camera 1's ray is found.
enum class StereoMethod : std::uint8_t {
  Paper,    ///< eq 21: z = a / (b - c), the ratio form of eq 19 (singular on a plane, see below)
  Lsq,      ///< both equations of eq 19 solved for z by least squares (docs/math.md §5); camera 1 exact
  Optimal,  ///< minimal reprojection error (Lindstrom 2010, niter2) in undistorted pixels, then depth
  Auto,     ///< optimal correction, then eq 21 where it is well conditioned and Lsq elsewhere
};

/// Per-point outcome. Anything but Ok / NearSingular means the 3D point is not usable.
enum class PointStatus : std::uint8_t {
  Ok = 0,
  NearSingular = 1,       ///< eq 21 ill-conditioned here (conditioning < threshold); Lsq/Optimal are fine
  RaysParallel = 2,       ///< the two viewing rays are parallel within 1e-10 rad: no depth
  BehindCamera = 3,       ///< the solution lies behind camera 1 or camera 2
  OutsideDistortion = 4,  ///< a pixel lies where the distortion is not one-to-one (|k| rho^2 >= 1; a lens past its fold)
  InvalidInput = 5,       ///< a pixel coordinate is not finite
};

const char* toString(StereoMethod m);
const char* toString(PointStatus s);
/// "paper" | "lsq" | "optimal" | "auto"; throws asv::InputError otherwise.
StereoMethod parseStereoMethod(const std::string& name);

/// Two calibrated cameras and c2Mc1 (eq 20: P_c2 = R P_c1 + t).
class StereoRig {
 public:
  /// Throws asv::DegenerateError if the baseline |t| is below 1e-9 m (no stereo).
  StereoRig(const CameraModel& camera1, const CameraModel& camera2, const Pose& c2Mc1);
  const CameraModel& camera1() const { return cam1_; }
  const CameraModel& camera2() const { return cam2_; }
  const Pose& c2Mc1() const { return c2Mc1_; }

 private:
  CameraModel cam1_, cam2_;
  Pose c2Mc1_;
};

struct StereoOptions {
  StereoMethod method = StereoMethod::Auto;
  /// A point is NearSingular when its conditioning falls below this (Auto then uses Lsq).
  double near_singular_threshold = 0.1;
  bool refine = true;  ///< stereoTargetPose: refine the pose on the reprojection error in both images
};

struct StereoPoint {
  Eigen::Vector3d P_c1 = Eigen::Vector3d::Zero();  ///< reconstructed point in C1 (m)
  double a = 0.0, b = 0.0, c = 0.0;                  ///< eq 21's terms on the pixels given (z = a / (b - c))
  /// Depth sensitivity to camera-2 pixel noise of Lsq divided by that of eq 21, in [0, 1]:
  /// 1 where eq 21 loses nothing, 0 on its singular plane t_x y_c2 = t_y x_c2 (docs/math.md §5).
  double conditioning = 0.0;
  PointStatus status = PointStatus::Ok;
  StereoMethod method = StereoMethod::Auto;  ///< the method actually used for the depth
  Eigen::Vector2d reprojection_px = Eigen::Vector2d::Zero();  ///< Optimal/Auto: |pixel correction| in C1, C2
};

/// Reconstructs one point from distorted pixels (u, v) in each camera (ViSP convention).
/// Throws asv::InputError if a pixel is not finite; every geometric problem is a status instead.
StereoPoint reconstruct(const StereoRig& rig, const Eigen::Vector2d& uv1, const Eigen::Vector2d& uv2,
                        const StereoOptions& options = {});

}  // namespace asv
