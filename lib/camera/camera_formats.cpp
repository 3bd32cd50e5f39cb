// SPDX-License-Identifier: GPL-2.0-or-later
#include "camera/camera_formats.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <sstream>

#include "geometry/error.h"
#include "io/yaml_fields.h"

namespace asv {
namespace {
bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string head(const std::string& file, std::size_t bytes) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file + ": cannot open camera file (missing or unreadable)");
  std::string text(bytes, '\0');
  in.read(text.data(), static_cast<std::streamsize>(bytes));
  text.resize(static_cast<std::size_t>(in.gcount()));
  return text;
}

/// The numbers of a FileStorage matrix node, row by row; throws naming the node otherwise.
cv::Mat1d matrixNode(const cv::FileStorage& fs, const std::string& file, const std::string& name) {
  const cv::FileNode n = fs[name];
  if (n.empty()) throw InputError(file + ": no '" + name + "' node (an OpenCV calibration file has camera_matrix, distortion_coefficients, image_width, image_height)");
  // The declared size is checked before OpenCV allocates it (a mangled 'rows' would ask for
  // gigabytes): a small matrix whose data has rows x cols numbers.
  const cv::FileNode rows = n["rows"], cols = n["cols"], data = n["data"];
  if (!n.isMap() || !rows.isInt() || !cols.isInt() || !data.isSeq() || static_cast<int>(rows) < 1 || static_cast<int>(rows) > 16 ||
      static_cast<int>(cols) < 1 || static_cast<int>(cols) > 16 || data.size() != static_cast<std::size_t>(static_cast<int>(rows)) * static_cast<std::size_t>(static_cast<int>(cols))) {
    throw InputError(file + ": '" + name + "' must be an opencv-matrix of at most 16 x 16 with rows, cols and rows x cols data");
  }
  cv::Mat m;
  try {
    n >> m;
  } catch (const cv::Exception& e) {
    throw InputError(file + ": '" + name + "' is not a matrix: " + e.what());
  }
  if (m.empty() || m.channels() != 1) throw InputError(file + ": '" + name + "' is not a one-channel matrix");
  cv::Mat1d out;
  m.convertTo(out, CV_64F);
  if (!std::all_of(out.begin(), out.end(), [](double v) { return std::isfinite(v); })) {
    std::string msg = file;
    msg += ": '";
    msg += name;
    msg += "' has a value that is not finite";
    throw InputError(msg);
  }
  return out;
}

int sizeNode(const cv::FileStorage& fs, const std::string& file, const std::string& name) {
  const cv::FileNode n = fs[name];
  if (n.empty() || !n.isInt()) throw InputError(file + ": '" + name + "' must be a whole number of pixels");
  const int v = static_cast<int>(n);
  if (v <= 0 || v > 1000000) throw InputError(file + ": '" + name + "' = " + std::to_string(v) + " (expected 1 .. 1000000)");
  return v;
}

LensDistortion lensFromCoefficients(const Eigen::VectorXd& d, const std::string& where) {
  const Eigen::Index n = d.size();
  if (n != 0 && n != 4 && n != 5 && n != 8) {
    throw InputError(where + ": " + std::to_string(n) + " distortion coefficients (asv reads 4, 5 or 8: k1 k2 p1 p2 [k3 [k4 k5 k6]]; the thin-prism and tilt terms of 12 and 14 are not modelled)");
  }
  try {
    if (n == 0 || d.isZero(0.0)) return {};
    return LensDistortion(n == 8 ? DistortionModel::Rational : DistortionModel::BrownConrady, d);
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.what());
  }
}

CameraModel makeCamera(double fx, double fy, double u0, double v0, const LensDistortion& lens, int w, int h, const std::string& where) {
  if (!(fx > 0.0) || !(fy > 0.0)) {
    std::ostringstream msg;
    msg << where << ": focal lengths fx = " << fx << ", fy = " << fy << " px (expected > 0)";
    throw InputError(msg.str());
  }
  try {
    return CameraModel(fx, fy / fx, u0, v0, lens, w, h);
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.what());
  }
}
}  // namespace

CameraFileFormat cameraFileFormat(const std::string& file) {
  const std::string text = head(file, 4096);
  if (endsWith(file, ".xml")) return text.find("<opencv_storage>") != std::string::npos ? CameraFileFormat::OpenCv : CameraFileFormat::Visp;
  if (!endsWith(file, ".yaml") && !endsWith(file, ".yml")) {
    throw InputError(file + ": unknown camera file type (expected .xml for ViSP or OpenCV, .yaml/.yml for asv, OpenCV or Kalibr)");
  }
  if (text.rfind("%YAML:1.0", 0) == 0 || text.rfind("%YAML 1.0", 0) == 0 || text.find("camera_matrix") != std::string::npos) {
    return CameraFileFormat::OpenCv;
  }
  return isKalibrCamchain(file) ? CameraFileFormat::Kalibr : CameraFileFormat::Asv;
}

bool isKalibrCamchain(const std::string& file) {
  const std::string text = head(file, 4096);
  return text.find("cam0") != std::string::npos && text.find("camera_model") != std::string::npos;
}

namespace {
/// K, D and the image size of an OpenCV calibration file, whichever parser read them.
struct OpenCvParts {
  cv::Mat1d K, D;
  int width = 0, height = 0;
};

CameraModel cameraFromParts(const OpenCvParts& p, const std::string& file) {
  const cv::Mat1d& K = p.K;
  if (K.rows != 3 || K.cols != 3) throw InputError(file + ": camera_matrix must be 3x3, got " + std::to_string(K.rows) + "x" + std::to_string(K.cols));
  if (K(0, 1) != 0.0 || K(1, 0) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0 || K(2, 2) != 1.0) {
    throw InputError(file + ": camera_matrix must be [fx 0 cx; 0 fy cy; 0 0 1] (asv models no skew)");
  }
  if (p.D.rows != 1 && p.D.cols != 1) throw InputError(file + ": distortion_coefficients must be a row or a column");
  Eigen::VectorXd d(static_cast<Eigen::Index>(p.D.total()));
  for (Eigen::Index i = 0; i < d.size(); ++i) d[i] = p.D(static_cast<int>(i));
  const LensDistortion lens = lensFromCoefficients(d, file + ": distortion_coefficients");
  return makeCamera(K(0, 0), K(1, 1), K(0, 2), K(1, 2), lens, p.width, p.height, file);
}

/// A whole number in [lo, hi] from a YAML field, or an error naming it.
int wholeField(const io::Field& f, int lo, int hi) {
  const double v = f.number();
  if (v != std::floor(v) || v < lo || v > hi) f.fail("a whole number in " + std::to_string(lo) + " .. " + std::to_string(hi));
  return static_cast<int>(v);
}

cv::Mat1d matrixField(const io::Field& root, const std::string& file, const std::string& name) {
  if (!root.has(name)) throw InputError(file + ": no '" + name + "' node (an OpenCV calibration file has camera_matrix, distortion_coefficients, image_width, image_height)");
  const io::Field m = root[name];
  const int rows = wholeField(m["rows"], 1, 16), cols = wholeField(m["cols"], 1, 16);
  const io::Field data = m["data"];
  if (data.size() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols)) {
    data.fail("rows x cols = " + std::to_string(rows * cols) + " numbers, got " + std::to_string(data.size()));
  }
  cv::Mat1d out(rows, cols);
  for (int i = 0; i < rows * cols; ++i) out(i / cols, i % cols) = data[static_cast<std::size_t>(i)].number();
  return out;
}

/// OpenCV's YAML files are read by yaml-cpp: OpenCV 4.6's own YAML parser loops forever on some
/// malformed input (a stray '-' after an indented sequence entry, found by the fuzzer), and its
/// files are plain YAML 1.0 with an 'opencv-matrix' tag that yaml-cpp reads as any map.
OpenCvParts yamlParts(const std::string& file) {
  const io::Field root = io::Field::load(file);
  return {matrixField(root, file, "camera_matrix"), matrixField(root, file, "distortion_coefficients"), wholeField(root["image_width"], 1, 1000000),
          wholeField(root["image_height"], 1, 1000000)};
}

/// OpenCV's XML files are read by FileStorage, which reports malformed input by throwing
/// anywhere (opening, node lookup, conversion), cv::Exception or a standard one.
OpenCvParts xmlParts(const std::string& file) {
  try {
    cv::FileStorage fs;
    if (!fs.open(file, cv::FileStorage::READ)) throw InputError(file + ": cannot open as an OpenCV FileStorage file");
    return {matrixNode(fs, file, "camera_matrix"), matrixNode(fs, file, "distortion_coefficients"), sizeNode(fs, file, "image_width"),
            sizeNode(fs, file, "image_height")};
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(file + ": not a valid OpenCV FileStorage file: " + e.what());
  }
}
}  // namespace

CameraModel readOpenCvCamera(const std::string& file) {
  return cameraFromParts(endsWith(file, ".xml") ? xmlParts(file) : yamlParts(file), file);
}

void writeOpenCvCamera(const std::string& file, const CameraModel& c) {
  if (c.distortionModel() == DistortionModel::Paper) {
    throw InputError(file + ": the paper's radial k has no OpenCV form; calibrate with a brown_conrady model to write an OpenCV file");
  }
  const cv::Matx33d K(c.fx(), 0, c.u0(), 0, c.fy(), c.v0(), 0, 0, 1);
  const Eigen::VectorXd d = c.hasLens() ? c.lens().coefficients() : Eigen::VectorXd::Zero(5);
  cv::Mat1d D(1, static_cast<int>(d.size()));
  for (int i = 0; i < D.cols; ++i) D(0, i) = d[i];
  try {
    cv::FileStorage fs(file, cv::FileStorage::WRITE);
    if (!fs.isOpened()) throw InputError(file + ": cannot write OpenCV camera file");
    fs << "image_width" << c.width() << "image_height" << c.height() << "camera_matrix" << cv::Mat(K) << "distortion_coefficients" << D;
  } catch (const cv::Exception& e) {
    throw InputError(file + ": cannot write OpenCV camera file: " + e.what());
  }
}

std::vector<KalibrCamera> readKalibrCamchain(const std::string& file) {
  const io::Field root = io::Field::load(file);
  if (!root.has("cam0")) root.fail("a Kalibr camchain with cam0 (and cam1, ...)");
  std::vector<KalibrCamera> out;
  for (int n = 0; root.has("cam" + std::to_string(n)); ++n) {
    const io::Field cam = root["cam" + std::to_string(n)];
    if (cam["camera_model"].text() != "pinhole") cam["camera_model"].fail("pinhole (asv reads Kalibr's pinhole cameras)");
    const std::string model = cam.has("distortion_model") ? cam["distortion_model"].text() : "none";
    if (model != "radtan" && model != "none") cam["distortion_model"].fail("radtan or none (equidistant, fov and others are not modelled)");
    const Eigen::VectorXd in = cam["intrinsics"].vector(4);
    const Eigen::VectorXd d = model == "radtan" ? cam["distortion_coeffs"].vector(4) : Eigen::VectorXd();
    const Eigen::VectorXd res = cam["resolution"].vector(2);
    if (res[0] < 1 || res[1] < 1 || res[0] > 1e6 || res[1] > 1e6 || res[0] != std::floor(res[0]) || res[1] != std::floor(res[1])) {
      cam["resolution"].fail("[width, height] in whole pixels, 1 .. 1000000");
    }
    KalibrCamera k{makeCamera(in[0], in[1], in[2], in[3], lensFromCoefficients(d, file + ": " + cam.path() + ".distortion_coeffs"),
                              static_cast<int>(res[0]), static_cast<int>(res[1]), file + ": " + cam.path()),
                   std::nullopt};
    if (n > 0) {
      const io::Field T = cam["T_cn_cnm1"];
      if (!T.node().IsSequence() || T.size() != 4) T.fail("a 4x4 transform");
      Eigen::Matrix3d R;
      Eigen::Vector3d t;
      for (std::size_t i = 0; i < 3; ++i) {
        const Eigen::VectorXd row = T[i].vector(4);
        R.row(static_cast<Eigen::Index>(i)) = row.head<3>().transpose();
        t[static_cast<Eigen::Index>(i)] = row[3];
      }
      if (T[3].vector(4) != Eigen::Vector4d(0, 0, 0, 1)) T[3].fail("the last row 0 0 0 1");
      k.T_cn_cnm1 = Pose(T.checkedRotation(R, "a rotation block that is"), t);
    }
    out.push_back(k);
  }
  return out;
}

void writeKalibrCamchain(const std::string& file, const CameraModel& camera1, const CameraModel& camera2, const Pose& c2Mc1) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  int n = 0;
  for (const CameraModel* c : {&camera1, &camera2}) {
    const std::array<double, 8>& k = c->lens().all();
    if (c->distortionModel() == DistortionModel::Paper || k[4] != 0.0 || k[5] != 0.0 || k[6] != 0.0 || k[7] != 0.0) {
      throw InputError(file + ": camera" + std::to_string(n + 1) + "'s lens model has terms Kalibr's radtan cannot hold (k3, k4-k6 or the paper's k); calibrate with k3 fixed at 0");
    }
    out << YAML::Key << "cam" + std::to_string(n) << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "camera_model" << YAML::Value << "pinhole";
    out << YAML::Key << "intrinsics" << YAML::Value << YAML::Flow << YAML::BeginSeq << c->fx() << c->fy() << c->u0() << c->v0() << YAML::EndSeq;
    out << YAML::Key << "distortion_model" << YAML::Value << "radtan";
    out << YAML::Key << "distortion_coeffs" << YAML::Value << YAML::Flow << YAML::BeginSeq << k[0] << k[1] << k[2] << k[3] << YAML::EndSeq;
    out << YAML::Key << "resolution" << YAML::Value << YAML::Flow << YAML::BeginSeq << c->width() << c->height() << YAML::EndSeq;
    if (n == 1) {
      const Eigen::Matrix3d R = c2Mc1.rotation();
      out << YAML::Key << "T_cn_cnm1" << YAML::Value << YAML::BeginSeq;
      for (int i = 0; i < 3; ++i) out << YAML::Flow << YAML::BeginSeq << R(i, 0) << R(i, 1) << R(i, 2) << c2Mc1.t[i] << YAML::EndSeq;
      out << YAML::Flow << YAML::BeginSeq << 0.0 << 0.0 << 0.0 << 1.0 << YAML::EndSeq << YAML::EndSeq;
    }
    out << YAML::EndMap;
    ++n;
  }
  out << YAML::EndMap;
  std::ofstream f(file);
  if (!f || !(f << out.c_str() << "\n")) throw InputError(file + ": cannot write Kalibr camchain");
}

}  // namespace asv
