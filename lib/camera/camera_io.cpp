// SPDX-License-Identifier: GPL-2.0-or-later
#include "camera/camera_io.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <visp3/core/vpXmlParserCamera.h>

#include "geometry/error.h"
#include "io/quiet_stdout.h"

namespace asv {
namespace {
bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// `raw` without leading and trailing white space.
std::string trimmed(const std::string& raw) {
  const std::size_t b = raw.find_first_not_of(" \t\r\n"), e = raw.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? "" : raw.substr(b, e - b + 1);
}

[[noreturn]] void unclosed(const std::string& file, const std::string& tag) {
  throw InputError(file + ": <" + tag + "> is not closed by </" + tag + ">");
}

/// Throws asv::InputError naming `file` and the element unless `raw` is one finite number (a whole
/// number of pixels for the image sizes).
void checkXmlNumber(const std::string& file, const std::string& tag, const std::string& raw) {
  const std::string v = trimmed(raw);
  std::size_t used = 0;
  double x = NAN;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  const bool size = tag == "image_width" || tag == "image_height";
  if (used == 0 || used != v.size() || !std::isfinite(x) || (size && (x < 0 || x > 1e6 || x != std::floor(x)))) {
    throw InputError(file + ": <" + tag + ">" + v + "</" + tag + ">: expected " +
                     (size ? "a whole number of pixels (0 .. 1000000)" : "a finite number"));
  }
}
}  // namespace

VispCamera readVispCameraXml(const std::string& file, const std::string& requested_name) {
  std::ifstream in(file);
  if (!in) throw InputError(file + ": cannot open camera file (missing or unreadable)");
  std::stringstream text;
  text << in.rdbuf();
  const std::string content = text.str();
  // ViSP's parser reads numbers as atof does: "abc" is 0, "321.4xyz" is 321.4, "inf" and "nan"
  // pass. Every numeric element must be one finite number (image sizes: a whole number of pixels).
  // (Plain searches, not std::regex: libstdc++'s regex recurses per character and overflows the
  // stack on a long element.)
  for (const std::string tag : {"px", "py", "u0", "v0", "kud", "kdu", "image_width", "image_height"}) {
    const std::string open = "<" + tag + ">", close = "</" + tag + ">";
    for (std::size_t at = content.find(open); at != std::string::npos; at = content.find(open, at + 1)) {
      const std::size_t begin = at + open.size(), end = content.find('<', begin);
      if (end == std::string::npos || content.compare(end, close.size(), close) != 0) {
        unclosed(file, tag);
      }
      checkXmlNumber(file, tag, content.substr(begin, end - begin));
    }
  }
  // ViSP 3.5's parser finds nothing when given an empty name: take the first <name> ourselves.
  std::string camera_name = requested_name;
  if (camera_name.empty()) {
    const std::size_t camera = content.find("<camera>");
    const std::size_t name = camera == std::string::npos ? camera : content.find("<name>", camera);
    const std::size_t name_end = name == std::string::npos ? name : content.find("</name>", name);
    if (name_end == std::string::npos) throw InputError(file + ": no <camera> with a <name> found (not a ViSP camera XML?)");
    camera_name = trimmed(content.substr(name + 6, name_end - name - 6));
    if (camera_name.find('<') != std::string::npos) throw InputError(file + ": the camera's <name> is not closed");
  }
  VispCamera out;
  for (const auto model : {vpCameraParameters::perspectiveProjWithDistortion, vpCameraParameters::perspectiveProjWithoutDistortion}) {
    vpXmlParserCamera parser;
    vpCameraParameters cam;
    int status = vpXmlParserCamera::SEQUENCE_ERROR;
    try {
      const io::QuietStdout quiet;  // the parser prints "Found camera with name"
      status = parser.parse(cam, file, camera_name, model);
    } catch (const std::exception& e) {
      throw InputError(file + ": not a valid ViSP camera XML: " + e.what());
    }
    if (status == vpXmlParserCamera::SEQUENCE_OK && cam.get_px() > 0.0 && cam.get_py() > 0.0) {
      out.parameters = cam;
      out.width = parser.getWidth();
      out.height = parser.getHeight();
      return out;
    }
  }
  throw InputError(file + ": no camera" + (camera_name.empty() ? "" : " named '" + camera_name + "'") +
                   " with a perspective model (px, py, u0, v0 [, kud, kdu]) found");
}

void writeVispCameraXml(const std::string& file, const CameraModel& cam, const std::string& camera_name) {
  vpXmlParserCamera parser;
  const io::QuietStdout quiet;
  if (parser.save(cam.toVisp(), file, camera_name, static_cast<unsigned>(cam.width()), static_cast<unsigned>(cam.height())) !=
      vpXmlParserCamera::SEQUENCE_OK) {
    throw InputError(file + ": cannot write ViSP camera XML");
  }
}

CameraModel cameraFromYaml(const io::Field& f) {
  const double fx = f["fx_px"].number(1e-9, 1e9);
  const double mu = f["mu"].number(1e-3, 1e3);
  const double k = f.has("k_px2") ? f["k_px2"].number(-1.0, 1.0) : 0.0;
  const int w = f.has("width_px") ? static_cast<int>(f["width_px"].number(0, 1e6)) : 0;
  const int h = f.has("height_px") ? static_cast<int>(f["height_px"].number(0, 1e6)) : 0;
  return CameraModel(fx, mu, f["u0_px"].number(), f["v0_px"].number(), k, w, h);
}

CameraModel readCameraYaml(const std::string& file) { return cameraFromYaml(io::Field::load(file)); }

void emitCamera(YAML::Emitter& out, const CameraModel& c) {
  out.SetDoublePrecision(17);
  out << YAML::BeginMap << YAML::Key << "fx_px" << YAML::Value << c.fx() << YAML::Key << "mu" << YAML::Value << c.mu()
      << YAML::Key << "u0_px" << YAML::Value << c.u0() << YAML::Key << "v0_px" << YAML::Value << c.v0() << YAML::Key
      << "k_px2" << YAML::Value << c.k() << YAML::Key << "width_px" << YAML::Value << c.width() << YAML::Key
      << "height_px" << YAML::Value << c.height() << YAML::EndMap;
}

void writeCameraYaml(const std::string& file, const CameraModel& cam) {
  YAML::Emitter out;
  emitCamera(out, cam);
  std::ofstream f(file);
  if (!f || !(f << out.c_str() << "\n")) throw InputError(file + ": cannot write camera file");
}

CameraModel readCamera(const std::string& file) {
  if (endsWith(file, ".xml")) {
    const VispCamera c = readVispCameraXml(file);
    return CameraModel::fromVisp(c.parameters, static_cast<int>(c.width), static_cast<int>(c.height));
  }
  if (endsWith(file, ".yaml") || endsWith(file, ".yml")) return readCameraYaml(file);
  throw InputError(file + ": unknown camera file type (expected .xml for ViSP or .yaml for asv)");
}

}  // namespace asv
