// SPDX-License-Identifier: GPL-2.0-or-later
// ViSP's pose files: vpPoseVector YAML ({rows: 6, cols: 1, data: [[tx], [ty], [tz], [tux], [tuy], [tuz]]},
// metres and theta-u radians), and the indexed pairs its hand-eye tools read
// (`pose_fPe_%d.yaml` or `pose_rPe_%d.yaml` with `pose_cPo_%d.yaml`).
#pragma once

#include <string>
#include <vector>

#include "geometry/pose.h"

namespace asv {

/// Throws asv::InputError naming the file for a missing, empty or malformed file, a value that is
/// not finite, a translation above 20 m (millimetres where metres are expected?) or a theta-u
/// angle above pi (degrees where radians are expected?).
Pose readVispPoseYaml(const std::string& file);
/// Same layout as vpPoseVector::saveYAML, with 17 significant digits instead of ViSP's 6.
void writeVispPoseYaml(const std::string& file, const Pose& pose, const std::string& comment = "");

struct PosePairs {
  std::vector<int> indices;         ///< indices present in both patterns, ascending
  std::vector<Pose> rMe, cMo;       ///< paired by index
  std::vector<int> only_first;      ///< indices with a robot pose but no camera pose
  std::vector<int> only_second;     ///< indices with a camera pose but no robot pose
};

/// Expands two printf-style patterns with one integer field (`%d`, `%02d`, ...) by listing the
/// directory, and pairs the files by index; gaps are allowed, as in ViSP's tools. Throws
/// asv::InputError for a bad pattern, a missing directory or no common index.
PosePairs readPosePairs(const std::string& first_pattern, const std::string& second_pattern);

}  // namespace asv
