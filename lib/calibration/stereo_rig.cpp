// SPDX-License-Identifier: GPL-2.0-or-later
#include "calibration/stereo_rig.h"

#include <cmath>

#include "geometry/error.h"

namespace asv {

SecondCameraResult calibrateSecondCamera(const Pose& eMc1, const std::vector<Pose>& c1Mo, const std::vector<Pose>& c2Mo) {
  if (c1Mo.empty() || c1Mo.size() != c2Mo.size()) {
    throw InputError("second camera: need the same number (>= 1) of camera-1 and camera-2 target poses, got " +
                     std::to_string(c1Mo.size()) + " and " + std::to_string(c2Mo.size()));
  }
  std::vector<Pose> each;
  std::vector<Quaternion> qs;
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < c1Mo.size(); ++i) {
    each.push_back(c2Mo[i] * c1Mo[i].inverse());  // eq 18: A_C2C1 = A_C2W A_C1W^-1
    qs.push_back(each.back().q);
    t += each.back().t;
  }
  SecondCameraResult out;
  out.c2Mc1 = Pose(meanRotation(qs), t / static_cast<double>(each.size()));
  out.eMc2 = eMc1 * out.c2Mc1.inverse();  // A_TC2 = A_TC1 A_C1W A_C2W^-1
  double sr = 0, st = 0;
  for (const Pose& p : each) {
    const PoseDistance d = distance(p, out.c2Mc1);
    out.per_view.push_back({d.rotation_rad * 180.0 / M_PI, d.translation_m * 1e3});
    sr += out.per_view.back().rotation_deg * out.per_view.back().rotation_deg;
    st += out.per_view.back().translation_mm * out.per_view.back().translation_mm;
  }
  out.rotation_rms_deg = std::sqrt(sr / static_cast<double>(each.size()));
  out.translation_rms_mm = std::sqrt(st / static_cast<double>(each.size()));
  return out;
}

RigFile makeRigFile(const CameraModel& camera1, const CameraModel& camera2, const Pose& eMc1, const Pose& eMc2) {
  return {StereoRig(camera1, camera2, eMc2.inverse() * eMc1), eMc1, eMc2};
}

}  // namespace asv
