// SPDX-License-Identifier: GPL-2.0-or-later
#include "camera/camera_io.h"

#include "camera/camera_formats.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <visp3/core/vpXmlParserCamera.h>

#include "geometry/error.h"
#include "io/quiet_stdout.h"

namespace asv {
namespace {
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
  f.allowOnly({"fx_px", "mu", "u0_px", "v0_px", "k_px2", "width_px", "height_px", "distortion"});
  const double fx = f["fx_px"].number(1e-9, 1e9);
  const double mu = f["mu"].number(1e-3, 1e3);
  const double k = f.has("k_px2") ? f["k_px2"].number(-1.0, 1.0) : 0.0;
  const int w = f.has("width_px") ? static_cast<int>(f["width_px"].number(0, 1e6)) : 0;
  const int h = f.has("height_px") ? static_cast<int>(f["height_px"].number(0, 1e6)) : 0;
  const double u0 = f["u0_px"].number(), v0 = f["v0_px"].number();
  if (!f.has("distortion")) return CameraModel(fx, mu, u0, v0, k, w, h);
  const io::Field d = f["distortion"];
  d.allowOnly({"model", "coefficients"});
  const DistortionModel model = parseDistortionModel(d["model"].text(), d.path());
  if (model == DistortionModel::Paper) d["model"].fail("brown_conrady, rational or none (the paper's model is the camera's k_px2)");
  if (k != 0.0) f["k_px2"].fail("no k_px2 beside a 'distortion' lens model (a camera has one or the other)");
  const io::Field c = d.has("coefficients") ? d["coefficients"] : d;
  Eigen::VectorXd coefficients;
  if (d.has("coefficients")) {
    if (!c.node().IsSequence()) c.fail("a sequence of numbers in OpenCV's order (k1, k2, p1, p2, k3[, k4, k5, k6])");
    coefficients = c.vector(c.size());
  }
  try {
    return CameraModel(fx, mu, u0, v0, LensDistortion(model, coefficients), w, h);
  } catch (const InputError& e) {
    d.fail(std::string("a valid lens model: ") + e.what());
  }
}

CameraModel readCameraYaml(const std::string& file) { return cameraFromYaml(io::Field::load(file)); }

void emitCamera(YAML::Emitter& out, const CameraModel& c) {
  out.SetDoublePrecision(17);
  out << YAML::BeginMap << YAML::Key << "fx_px" << YAML::Value << c.fx() << YAML::Key << "mu" << YAML::Value << c.mu()
      << YAML::Key << "u0_px" << YAML::Value << c.u0() << YAML::Key << "v0_px" << YAML::Value << c.v0();
  if (c.hasLens()) {
    out << YAML::Key << "distortion" << YAML::Value << YAML::BeginMap << YAML::Key << "model" << YAML::Value
        << toString(c.lens().model()) << YAML::Key << "coefficients" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    const Eigen::VectorXd coefficients = c.lens().coefficients();
    for (Eigen::Index i = 0; i < coefficients.size(); ++i) out << coefficients[i];
    out << YAML::EndSeq << YAML::EndMap;
  } else {
    out << YAML::Key << "k_px2" << YAML::Value << c.k();
  }
  out << YAML::Key << "width_px" << YAML::Value << c.width() << YAML::Key << "height_px" << YAML::Value << c.height()
      << YAML::EndMap;
}

void writeCameraYaml(const std::string& file, const CameraModel& cam) {
  YAML::Emitter out;
  emitCamera(out, cam);
  std::ofstream f(file);
  if (!f || !(f << out.c_str() << "\n")) throw InputError(file + ": cannot write camera file");
}

CameraModel readCamera(const std::string& file) {
  const CameraFileFormat format = cameraFileFormat(file);
  switch (format) {
    case CameraFileFormat::Visp: {
      const VispCamera c = readVispCameraXml(file);
      return CameraModel::fromVisp(c.parameters, static_cast<int>(c.width), static_cast<int>(c.height));
    }
    case CameraFileFormat::OpenCv: return readOpenCvCamera(file);
    case CameraFileFormat::Kalibr: return readKalibrCamchain(file).front().camera;
    case CameraFileFormat::Asv: return readCameraYaml(file);
  }
  return readCameraYaml(file);
}

}  // namespace asv
