// SPDX-License-Identifier: GPL-2.0-or-later
// The reference hand-eye solvers asv is compared with, on the same data: ViSP's
// vpHandEyeCalibration::calibrate and OpenCV's calibrateHandEye / calibrateRobotWorldHandEye.
// Eye-to-hand is passed to them the usual way (robot poses inverted).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "calibration/hand_eye.h"

namespace asv::peers {

enum class Peer { Visp, CvTsai, CvPark, CvHoraud, CvAndreff, CvDaniilidis, CvShah, CvLi };
const std::vector<Peer>& allPeers();
const char* toString(Peer p);

struct PeerResult {
  Pose X;            ///< eMc (rMc for eye-to-hand)
  /// rMo (eMo for eye-to-hand) when the method estimates it (OpenCV's robot-world methods, Shah and Li)
  std::optional<Pose> F;
  bool ok = false;   ///< false if the solver reported failure or returned non-finite values
  std::string note;  ///< why not ok
};

/// Runs one peer. ViSP's stdout chatter is suppressed.
PeerResult solve(Peer p, const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup);

}  // namespace asv::peers
