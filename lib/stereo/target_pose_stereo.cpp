// SPDX-License-Identifier: GPL-2.0-or-later
#include "stereo/target_pose_stereo.h"

#include "geometry/error.h"

namespace asv {

StereoTargetPose stereoTargetPose(const StereoRig& rig, const std::vector<Eigen::Vector3d>& object,
                                  const std::vector<Eigen::Vector2d>& pixels1, const std::vector<Eigen::Vector2d>& pixels2,
                                  const StereoOptions& options) {
  if (object.size() != pixels1.size() || object.size() != pixels2.size()) {
    throw InputError("stereo target pose: " + std::to_string(object.size()) + " object points but " +
                     std::to_string(pixels1.size()) + " and " + std::to_string(pixels2.size()) + " pixels");
  }
  std::vector<Eigen::Vector3d> a, b;
  for (std::size_t i = 0; i < object.size(); ++i) {
    const StereoPoint p = reconstruct(rig, pixels1[i], pixels2[i], options);
    if (p.status != PointStatus::Ok && p.status != PointStatus::NearSingular) continue;
    a.push_back(object[i]);
    b.push_back(p.P_c1);
  }
  if (a.size() < 3) {
    throw DegenerateError("stereo target pose: only " + std::to_string(a.size()) + " of " + std::to_string(object.size()) +
                          " points reconstruct (need 3)");
  }
  const AbsoluteOrientation ao = absoluteOrientation(a, b);
  return {ao.bMa, ao.rms_m, a.size()};
}

}  // namespace asv
