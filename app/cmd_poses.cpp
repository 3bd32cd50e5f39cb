// SPDX-License-Identifier: GPL-2.0-or-later
// asv poses: the target pose in every image of a recording, written as ViSP pose_cPo_%d.yaml files.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <visp3/io/vpImageIo.h>

#include "calibration/dataset_io.h"
#include "camera/camera_io.h"
#include "common.h"
#include "geometry/error.h"
#include "io/indexed_files.h"
#include "vision/target_finder.h"

namespace asv::app {

void addPoses(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  struct Options {
    std::string images, camera, target, output_dir;
    bool visp_compatible = false;
  };
  auto opt = std::make_shared<Options>();
  state->app = root.add_subcommand("poses", "Find the target in each image and write ViSP pose_cPo_%d.yaml files for asv handeye");
  state->app->add_option("--images", opt->images, "Images with one %d index, e.g. 'DIR/franka_image-%d.png'")->required();
  state->app->add_option("--camera", opt->camera, "ViSP camera XML (kud/kdu distortion honoured)")->required();
  state->app->add_option("--target", opt->target,
                         "chessboard:COLSxROWS:SQUARE_M | apriltag:36h11:SIZE_M | aprilgrid:COLSxROWS:TAG_M:SPACING | aprilgrid:KALIBR.yaml")
      ->required();
  state->app->add_option("--output-dir", opt->output_dir, "Where pose_cPo_%d.yaml go (same index as the image)")->required();
  state->app->add_flag("--visp-compatible", opt->visp_compatible,
                       "AprilTag: ViSP's corners and vpDetectorAprilTag::getPose (reproduces ViSP's tutorials)");
  state->app->add_flag("--json", state->json, "Print one JSON object");
  state->run = [state, opt]() {
    const TargetSpec spec = parseTargetSpec(opt->target);
    const VispCamera cam = readVispCameraXml(opt->camera);
    const std::map<int, std::string> images = io::expandIndexedPattern(opt->images);
    if (images.empty()) throw InputError("--images '" + opt->images + "': no image matches");
    std::filesystem::create_directories(opt->output_dir);
    nlohmann::json written = nlohmann::json::array();
    std::vector<int> not_found;
    TargetFinder finder(spec, opt->visp_compatible);
    for (const auto& [index, file] : images) {
      vpImage<unsigned char> I;
      try {
        vpImageIo::read(I, file);
      } catch (const std::exception& e) {
        throw InputError(file + ": cannot read image: " + e.what());
      }
      if (cam.width && (I.getWidth() != cam.width || I.getHeight() != cam.height)) {
        throw InputError(file + ": image is " + std::to_string(I.getWidth()) + "x" + std::to_string(I.getHeight()) + " but " +
                         opt->camera + " was calibrated at " + std::to_string(cam.width) + "x" + std::to_string(cam.height));
      }
      const std::optional<TargetPose> pose = finder.find(I, cam.parameters);
      if (!pose) {
        not_found.push_back(index);
        if (!state->json) std::cerr << "asv: " << file << ": target not found, skipped\n";
        continue;
      }
      const std::string out_file = (std::filesystem::path(opt->output_dir) / ("pose_cPo_" + std::to_string(index) + ".yaml")).string();
      writeVispPoseYaml(out_file, pose->cMo, "cMo from " + file + " (" + opt->target + ")");
      written.push_back({{"index", index}, {"image", file}, {"file", out_file}, {"reprojection_rms_px", pose->reprojection_rms_px}});
      if (!state->json) {
        std::cout << std::fixed << std::setprecision(3) << "image " << index << ": reprojection RMS " << pose->reprojection_rms_px
                  << " px -> " << out_file << "\n";
      }
    }
    if (written.empty()) throw DegenerateError("the target was found in none of the " + std::to_string(images.size()) + " images");
    if (state->json) printJson({{"poses", written}, {"not_found", not_found}, {"output_dir", opt->output_dir}});
    return 0;
  };
  out.push_back(std::move(cmd));
}

}  // namespace asv::app
