// SPDX-License-Identifier: GPL-2.0-or-later
// Camera files: ViSP camera XML (vpXmlParserCamera; pinhole + kud/kdu) and asv's YAML for the full
// paper model or a lens model (config/cameras/*.yaml); readCamera() takes every format asv reads.
#pragma once

#include <string>
#include <visp3/core/vpCameraParameters.h>

#include "camera/camera_model.h"
#include "io/yaml_fields.h"

namespace asv {

/// ViSP camera XML as ViSP reads it: with distortion (kud/kdu) when the file has it, else without.
struct VispCamera {
  vpCameraParameters parameters;
  unsigned width = 0, height = 0;
};
/// Throws asv::InputError if the file is missing, malformed or has no camera `camera_name`
/// (empty: the first camera in the file).
VispCamera readVispCameraXml(const std::string& file, const std::string& camera_name = "");
/// Writes `cam` with vpXmlParserCamera; throws asv::InputError if it cannot.
void writeVispCameraXml(const std::string& file, const CameraModel& cam, const std::string& camera_name = "Camera");

/// Keys: fx_px, mu, u0_px, v0_px, k_px2 (optional, 0), width_px, height_px (optional), and
/// optionally a lens model instead of k_px2: distortion: {model: brown_conrady | rational | none,
/// coefficients: [k1, k2, p1, p2, k3(, k4, k5, k6)]} (OpenCV's order, normalised coordinates).
CameraModel readCameraYaml(const std::string& file);
/// The same mapping, from a node inside another file (e.g. a rig file).
CameraModel cameraFromYaml(const io::Field& f);
void emitCamera(YAML::Emitter& out, const CameraModel& cam);
void writeCameraYaml(const std::string& file, const CameraModel& cam);
/// Any camera file asv reads, told apart by its content (camera_formats.h): ViSP XML, OpenCV
/// FileStorage (YAML or XML), a Kalibr camchain (its cam0) or asv's YAML.
CameraModel readCamera(const std::string& file);

}  // namespace asv
