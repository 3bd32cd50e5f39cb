// SPDX-License-Identifier: GPL-2.0-or-later
// asv poses: the target pose in every image of a recording, written as ViSP pose_cPo_%d.yaml files.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <visp3/io/vpImageIo.h>

#include "calibration/dataset_io.h"
#include "camera/camera_formats.h"
#include "camera/camera_io.h"
#include "common.h"
#include "geometry/error.h"
#include "io/indexed_files.h"
#include "vision/target_finder.h"

namespace asv::app {
namespace {
/// The image, refused by name when unreadable or not the size `camera` was calibrated at (0: any).
vpImage<unsigned char> readImage(const std::string& file, unsigned width, unsigned height, const std::string& camera) {
  vpImage<unsigned char> I;
  try {
    vpImageIo::read(I, file);
  } catch (const std::exception& e) {
    throw InputError(file + ": cannot read image: " + e.what());
  }
  if (width && (I.getWidth() != width || I.getHeight() != height)) {
    throw InputError(file + ": image is " + std::to_string(I.getWidth()) + "x" + std::to_string(I.getHeight()) + " but " + camera +
                     " was calibrated at " + std::to_string(width) + "x" + std::to_string(height));
  }
  return I;
}
}  // namespace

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
  state->app->add_option("--camera", opt->camera,
                         "Camera file: ViSP XML (its kud/kdu model as ViSP applies it), asv YAML, OpenCV FileStorage or Kalibr "
                         "camchain (their lens models honoured)")
      ->required();
  state->app->add_option("--target", opt->target,
                         "chessboard:COLSxROWS:SQUARE_M | apriltag:36h11:SIZE_M | aprilgrid:COLSxROWS:TAG_M:SPACING | aprilgrid:KALIBR.yaml")
      ->required();
  state->app->add_option("--output-dir", opt->output_dir, "Where pose_cPo_%d.yaml go (same index as the image)")->required();
  state->app->add_flag("--visp-compatible", opt->visp_compatible,
                       "AprilTag: ViSP's corners and vpDetectorAprilTag::getPose (reproduces ViSP's tutorials)");
  state->app->add_flag("--json", state->json, "Print one JSON object");
  state->run = [state, opt]() {
    const TargetSpec spec = parseTargetSpec(opt->target);
    // ViSP's XML through ViSP's own model (its results reproduced); any other file as an asv camera.
    const bool visp_xml = cameraFileFormat(opt->camera) == CameraFileFormat::Visp;
    const VispCamera cam = visp_xml ? readVispCameraXml(opt->camera) : VispCamera{};
    const std::optional<CameraModel> model = visp_xml ? std::nullopt : std::optional<CameraModel>(readCamera(opt->camera));
    const unsigned width = visp_xml ? cam.width : static_cast<unsigned>(model->width());
    const unsigned height = visp_xml ? cam.height : static_cast<unsigned>(model->height());
    const std::map<int, std::string> images = io::expandIndexedPattern(opt->images);
    if (images.empty()) throw InputError("--images '" + opt->images + "': no image matches");
    std::filesystem::create_directories(opt->output_dir);
    nlohmann::json written = nlohmann::json::array();
    std::vector<int> not_found;
    TargetFinder finder(spec, opt->visp_compatible);
    for (const auto& [index, file] : images) {
      const vpImage<unsigned char> I = readImage(file, width, height, opt->camera);
      const std::optional<TargetPose> pose = visp_xml ? finder.find(I, cam.parameters) : finder.find(I, *model);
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
    if (written.empty()) throw DegenerateError("the target was found in none of the " + std::to_string(images.size()) + " images" + targetNotFoundHint(spec));
    if (state->json) printJson({{"poses", written}, {"not_found", not_found}, {"output_dir", opt->output_dir}});
    return 0;
  };
  out.push_back(std::move(cmd));
}

}  // namespace asv::app
