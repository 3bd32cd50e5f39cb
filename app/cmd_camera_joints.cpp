// SPDX-License-Identifier: GPL-2.0-or-later
// asv camera-joints: one camera joint's axis, point and zero offset in the hand frame from a real
// recording: ViSP pose files of the target in the camera (pose_cPo_%d.yaml), the joint's encoder
// reading of each view, and the camera's pose in the hand at the joint's kinematic zero.
#include <fstream>
#include <iomanip>
#include <iostream>

#include "calibration/dataset_io.h"
#include "calibration/joint_axis.h"
#include "common.h"
#include "geometry/error.h"
#include "geometry/units.h"
#include "io/indexed_files.h"

namespace asv::app {

void addCameraJoints(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  struct Options {
    std::string cMo_pattern, readings, eMc, output;
  };
  auto opt = std::make_shared<Options>();
  state->app = root.add_subcommand("camera-joints",
                                   "A camera joint's axis, point and zero offset in {E} from ViSP pose files taken at known joint readings (docs/active.md)");
  state->app->add_option("--cMo", opt->cMo_pattern, "Target-in-camera poses, ViSP vpPoseVector YAML with one %d index (e.g. DIR/pose_cPo_%d.yaml)")
      ->required();
  state->app->add_option("--readings", opt->readings, "The joint's reading of each pose file, and the reference view (YAML, docs/active.md)")->required();
  state->app->add_option("--eMc", opt->eMc, "The camera's pose in the hand at the kinematic zero, ViSP pose YAML (e.g. asv handeye --output)")->required();
  state->app->add_option("--output", opt->output, "Write the joint as a scenario's camera joint entry (YAML)");
  state->app->add_flag("--json", state->json, "Print the result as JSON");
  state->run = [state, opt]() {
    const JointReadings readings = readJointReadings(opt->readings);
    const Pose eMc_zero = readVispPoseYaml(opt->eMc);
    const std::map<int, std::string> files = io::expandIndexedPattern(opt->cMo_pattern);
    std::vector<JointView> views;
    std::size_t reference = 0;
    for (std::size_t k = 0; k < readings.indices.size(); ++k) {
      const int index = readings.indices[k];
      const auto it = files.find(index);
      if (it == files.end()) {
        throw InputError(opt->readings + ": view " + std::to_string(index) + " has no pose file matching '" + opt->cMo_pattern + "'");
      }
      JointView v;
      v.reading_rad = readings.reading_rad[k];
      v.cMo = readVispPoseYaml(it->second);
      v.station = readings.stations[k];
      if (index == readings.reference_index) reference = views.size();
      views.push_back(v);
    }
    const JointAxisFit fit = fitJointAxis(views, reference, eMc_zero);
    const nlohmann::json j = json::jointAxisFit(fit);
    std::ostringstream entry;
    entry << std::setprecision(9) << "{axis_in_E: [" << fit.axis_in_E.x() << ", " << fit.axis_in_E.y() << ", " << fit.axis_in_E.z() << "], point_in_E_mm: ["
          << fit.point_in_E.x() * 1e3 << ", " << fit.point_in_E.y() * 1e3 << ", " << fit.point_in_E.z() * 1e3
          << "], zero_offset_deg: " << fit.zero_offset_rad * kDegPerRad << "}";
    if (!opt->output.empty()) {
      std::ofstream f(opt->output);
      f << "# asv camera-joints from " << opt->cMo_pattern << " and " << opt->readings << ": one entry of a scenario's camera1_joints / camera2_joints\n- "
        << entry.str() << "\n";
      if (!f) throw InputError("--output " + opt->output + ": cannot write the file");
    }
    if (state->json) {
      printJson(j);
    } else {
      std::cout << std::setprecision(6) << fit.views << " views of the reference's station; residuals: angle " << fit.angle_rms_rad * kDegPerRad
                << " deg, axis " << fit.axis_rms_rad * kDegPerRad << " deg, translation " << fit.translation_rms_m * 1e3 << " mm RMS; gain "
                << fit.gain << "\n"
                << "joint: " << entry.str() << "\n";
      if (!opt->output.empty()) std::cout << "written: " << opt->output << "\n";
    }
    return 0;
  };
  out.push_back(std::move(cmd));
}

}  // namespace asv::app
