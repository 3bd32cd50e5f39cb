// SPDX-License-Identifier: GPL-2.0-or-later
// The simulated calibration run: the arm takes N views of an AprilGrid with both cameras (rendered
// with the TRUE rig), each image gives the grid pose (vpPose on the corners, undistorted with the
// camera model), hand-eye calibration gives eMc1 and eMc2, eq 18 the rig c2Mc1 - the whole image
// -> pose -> hand-eye -> rig chain a real calibration goes through, with its error known.
#pragma once

#include <string>

#include "servo/scenario.h"

namespace asv {

/// Throws asv::DegenerateError when fewer than 3 usable views remain (with the counts).
RigCalibrationResult calibrateRigInSimulation(const Scenario& scenario, const RigCalibrationOptions& options = {});

/// Runs the calibration a scenario asks for (`calibration:` without `rig:`; several seconds of
/// rendering and detection) and gives its eMc1 / eMc2 to the controller's rig. Does nothing for a
/// scenario that asks for none. Throws as calibrateRigInSimulation.
void runScenarioCalibration(Scenario& scenario);

/// loadScenario, then runScenarioCalibration: the scenario as the estimator and the controller use it.
Scenario loadCalibratedScenario(const std::string& file);

}  // namespace asv
