// SPDX-License-Identifier: GPL-2.0-or-later
#include "calibration/second_camera.h"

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
  const Spread spread = spreadAbout(out.c2Mc1, each);
  out.per_view = spread.per_view;
  out.rotation_rms_deg = spread.rotation_rms_deg;
  out.translation_rms_mm = spread.translation_rms_mm;
  return out;
}

}  // namespace asv
