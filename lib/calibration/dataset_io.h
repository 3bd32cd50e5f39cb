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

/// One camera joint's recording for `asv camera-joints` (docs/active.md, "Real recordings"): the
/// hand still at one or more stations, the joint alone turned between views; per view the index of
/// its pose file (ViSP's pose_cPo_%d.yaml), the joint's encoder reading and the station.
struct JointReadings {
  std::vector<int> indices;          ///< pose-file indices, in the file's order
  std::vector<double> reading_rad;   ///< one per index
  std::vector<int> stations;         ///< one per index (0 when not given)
  int reference_index = 0;           ///< the pose-file index taken at the kinematic zero (where eMc was calibrated)
};

/// Reads
///   unit: deg               # deg or rad
///   reference: 4            # the pose-file index at the kinematic zero
///   views:
///     - {index: 0, reading: -12.0}
///     - {index: 1, reading: -6.0, station: 0}
/// Throws asv::InputError naming the file and the field: fewer than 3 views, an index given twice,
/// a reading that is not finite or beyond one turn, a reference that is not one of the views, an
/// unknown key.
JointReadings readJointReadings(const std::string& file);

}  // namespace asv
