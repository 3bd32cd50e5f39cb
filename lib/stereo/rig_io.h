// SPDX-License-Identifier: GPL-2.0-or-later
// Stereo rig files: {camera1: <camera>, camera2: <camera>, c2Mc1: <pose>}, where a camera is an
// inline asv camera mapping or a path (relative to the rig file) to a ViSP XML or asv YAML camera,
// and a pose is {translation_m, quaternion_wxyz | theta_u_rad | rotation_matrix}. Optional eMc1,
// eMc2 are kept. Every camera needs its image size. A Kalibr camchain (cam0 = camera1, cam1 =
// camera2, T_cn_cnm1 = c2Mc1) is read as a rig file too.
#pragma once

#include <optional>
#include <string>

#include "stereo/general_solution.h"

namespace asv {

struct RigFile {
  StereoRig rig;
  std::optional<Pose> eMc1, eMc2;
};

/// Throws asv::InputError naming the file and field on any problem (asv::DegenerateError for a
/// zero baseline).
RigFile loadRig(const std::string& file);
void saveRig(const std::string& file, const RigFile& rig);

/// The rig of two hand-mounted cameras, c2Mc1 = eMc2^-1 eMc1, with the hand-eye poses kept beside it.
RigFile makeRigFile(const CameraModel& camera1, const CameraModel& camera2, const Pose& eMc1, const Pose& eMc2);

}  // namespace asv
