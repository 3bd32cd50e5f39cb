// SPDX-License-Identifier: GPL-2.0-or-later
// Camera files of other tools, with their lens models:
// - OpenCV cv::FileStorage (YAML or XML) as OpenCV's calibration sample writes it: camera_matrix
//   (3x3), distortion_coefficients (4, 5 or 8, OpenCV's order), image_width, image_height;
// - Kalibr camchain YAML: cam0, cam1, ... each with camera_model pinhole, intrinsics [fu, fv, pu,
//   pv], distortion_model radtan (k1, k2, r1 = p1, r2 = p2) or none, resolution [w, h], and from
//   cam1 on T_cn_cnm1 (4x4, maps camera n-1 coordinates into camera n: c2Mc1 for cam1).
// Both tools place the centre of the top-left pixel at (0, 0), as ViSP and asv do.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "camera/camera_model.h"
#include "geometry/pose.h"

namespace asv {

enum class CameraFileFormat { Visp, OpenCv, Kalibr, Asv };

/// Tells the format from the file's content (an OpenCV '%YAML:1.0' header or <opencv_storage>, a
/// camchain's cam0 with camera_model, a ViSP <root>/<camera>); the extension decides between XML and
/// YAML. Throws asv::InputError for a missing file or another extension.
CameraFileFormat cameraFileFormat(const std::string& file);
/// Whether the file (whatever its name) holds a Kalibr camchain: cam0 with a camera_model.
bool isKalibrCamchain(const std::string& file);

/// Throws asv::InputError naming the file and the node on anything missing or malformed (a model
/// OpenCV has but asv not, e.g. 12 or 14 coefficients, is named too).
CameraModel readOpenCvCamera(const std::string& file);
/// Writes the four nodes above (YAML or XML by the extension); throws asv::InputError for a paper-k
/// camera, whose model OpenCV has not, or a file that cannot be written.
void writeOpenCvCamera(const std::string& file, const CameraModel& camera);

struct KalibrCamera {
  CameraModel camera;
  std::optional<Pose> T_cn_cnm1;  ///< this camera's pose from the previous one (cam1 on)
};
/// Every camera of the chain in order; throws asv::InputError for a model other than pinhole with
/// radtan or none (equidistant, fov, ... are named), a non-orthonormal T_cn_cnm1, no cam0.
std::vector<KalibrCamera> readKalibrCamchain(const std::string& file);
/// cam0 = camera1, cam1 = camera2 with T_cn_cnm1 = c2Mc1. Throws asv::InputError for a camera that
/// radtan cannot hold (k3 or rational terms not zero, the paper's k).
void writeKalibrCamchain(const std::string& file, const CameraModel& camera1, const CameraModel& camera2, const Pose& c2Mc1);

}  // namespace asv
