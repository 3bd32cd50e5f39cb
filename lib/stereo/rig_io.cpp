// SPDX-License-Identifier: GPL-2.0-or-later
#include "stereo/rig_io.h"

#include <filesystem>
#include <fstream>

#include "camera/camera_formats.h"
#include "camera/camera_io.h"
#include "geometry/error.h"
#include "io/indexed_files.h"
#include "io/yaml_fields.h"

namespace asv {
namespace {
constexpr double kMaxBaseline = 100.0;  // m; larger values are almost surely millimetres

CameraModel cameraField(const io::Field& f, const std::string& rig_file) {
  if (!f.node().IsScalar()) return cameraFromYaml(f);
  return readCamera(io::resolveRelative(rig_file, f.text()));
}

void requireSize(const CameraModel& c, const io::Field& f, const std::string& rig_file) {
  if (c.width() > 0 && c.height() > 0) return;
  if (f.node().IsScalar()) throw InputError(rig_file + ": " + f.path() + " (" + f.text() + ") has no image size (a rig's cameras need width and height)");
  f.fail("a camera with its image size (width_px and height_px > 0)");
}

RigFile loadKalibrRig(const std::string& file) {
  const std::vector<KalibrCamera> chain = readKalibrCamchain(file);
  if (chain.size() != 2) throw InputError(file + ": a Kalibr camchain of " + std::to_string(chain.size()) + " cameras (a rig file needs exactly cam0 and cam1)");
  return {StereoRig(chain[0].camera, chain[1].camera, *chain[1].T_cn_cnm1), std::nullopt, std::nullopt};
}
}  // namespace

RigFile loadRig(const std::string& file) {
  if (isKalibrCamchain(file)) return loadKalibrRig(file);
  const io::Field root = io::Field::load(file);
  const CameraModel c1 = cameraField(root["camera1"], file);
  const CameraModel c2 = cameraField(root["camera2"], file);
  requireSize(c1, root["camera1"], file);
  requireSize(c2, root["camera2"], file);
  const Pose c2Mc1 = root["c2Mc1"].pose();
  if (c2Mc1.t.norm() > kMaxBaseline) root["c2Mc1"].fail("a baseline in metres (above 100 m looks like millimetres)");
  RigFile out{StereoRig(c1, c2, c2Mc1), std::nullopt, std::nullopt};
  if (root.has("eMc1")) out.eMc1 = root["eMc1"].pose();
  if (root.has("eMc2")) out.eMc2 = root["eMc2"].pose();
  return out;
}

void saveRig(const std::string& file, const RigFile& rig) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "camera1" << YAML::Value;
  emitCamera(out, rig.rig.camera1());
  out << YAML::Key << "camera2" << YAML::Value;
  emitCamera(out, rig.rig.camera2());
  out << YAML::Key << "c2Mc1" << YAML::Value;
  io::emitPose(out, rig.rig.c2Mc1());
  if (rig.eMc1) {
    out << YAML::Key << "eMc1" << YAML::Value;
    io::emitPose(out, *rig.eMc1);
  }
  if (rig.eMc2) {
    out << YAML::Key << "eMc2" << YAML::Value;
    io::emitPose(out, *rig.eMc2);
  }
  out << YAML::EndMap;
  std::ofstream f(file);
  if (!f || !(f << out.c_str() << "\n")) throw InputError(file + ": cannot write rig file");
}

RigFile makeRigFile(const CameraModel& camera1, const CameraModel& camera2, const Pose& eMc1, const Pose& eMc2) {
  return {StereoRig(camera1, camera2, eMc2.inverse() * eMc1), eMc1, eMc2};
}

}  // namespace asv
