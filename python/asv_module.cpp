// SPDX-License-Identifier: GPL-2.0-or-later
// The `asv` Python module (package asv, extension asv._asv): a thin edge over libasv, like app/.
// Arrays in and out are numpy float64; poses are 4x4 homogeneous matrices aMb (coordinates of b
// into a), metres and radians unless a name says _mm or _deg.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <lcm/lcm-cpp.hpp>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "calibration/compare.h"
#include "calibration/cross_validation.h"
#include "calibration/dataset_io.h"
#include "calibration/hand_eye.h"
#include "calibration/verdict.h"
#include "geometry/error.h"
#include "json/json.h"
#include "messaging/message_json.h"
#include "robot/robot_io.h"
#include "robot/screw_chain.h"
#include "servo/footage_tracker.h"
#include "servo/stereo_images.h"
#include "stereo/batch.h"
#include "stereo/rig_io.h"

namespace py = pybind11;
using asv::InputError;
using asv::Pose;

namespace {

// ---- conversions --------------------------------------------------------------------------------

std::string at(const std::string& name, py::ssize_t i) { return name + "[" + std::to_string(i) + "]"; }

/// A float64 array of exactly `ndim` dimensions; InputError naming `name` otherwise (no conversion
/// of other dtypes: an int or float32 array is refused, not silently cast).
py::array_t<double> floatArray(const py::handle& obj, const std::string& name, int ndim) {
  if (!py::isinstance<py::array>(obj)) throw InputError(name + ": expected a numpy array of float64, got " + std::string(py::str(obj.get_type())));
  const py::array a = py::reinterpret_borrow<py::array>(obj);
  if (!a.dtype().is(py::dtype::of<double>())) {
    throw InputError(name + ": expected dtype float64, got " + std::string(py::str(a.dtype())));
  }
  if (a.ndim() != ndim) throw InputError(name + ": expected " + std::to_string(ndim) + " dimensions, got " + std::to_string(a.ndim()));
  return py::reinterpret_borrow<py::array_t<double>>(obj);
}

Eigen::Matrix4d matrixAt(const py::array_t<double>& a, py::ssize_t n, bool stacked) {
  Eigen::Matrix4d M;
  for (py::ssize_t i = 0; i < 4; ++i) {
    for (py::ssize_t j = 0; j < 4; ++j) M(i, j) = stacked ? a.at(n, i, j) : a.at(i, j);
  }
  return M;
}

Pose poseFrom(const Eigen::Matrix4d& M, const std::string& name) {
  if (!M.allFinite()) throw InputError(name + ": a value is NaN or infinite");
  try {
    return Pose::fromMatrix(M);
  } catch (const InputError& e) {
    throw InputError(name + ": " + e.what());
  }
}

/// (N, 4, 4) homogeneous matrices.
std::vector<Pose> posesFrom(const py::handle& obj, const std::string& name) {
  const py::array_t<double> a = floatArray(obj, name, 3);
  if (a.shape(1) != 4 || a.shape(2) != 4) {
    throw InputError(name + ": expected shape (N, 4, 4), got (" + std::to_string(a.shape(0)) + ", " + std::to_string(a.shape(1)) + ", " +
                     std::to_string(a.shape(2)) + ")");
  }
  std::vector<Pose> out;
  for (py::ssize_t n = 0; n < a.shape(0); ++n) out.push_back(poseFrom(matrixAt(a, n, true), at(name, n)));
  return out;
}

Pose poseFromObject(const py::handle& obj, const std::string& name) {
  const py::array_t<double> a = floatArray(obj, name, 2);
  if (a.shape(0) != 4 || a.shape(1) != 4) throw InputError(name + ": expected shape (4, 4)");
  return poseFrom(matrixAt(a, 0, false), name);
}

py::array_t<double> matrixArray(const Pose& p) {
  py::array_t<double> out({4, 4});
  const Eigen::Matrix4d M = p.matrix();
  auto w = out.mutable_unchecked<2>();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) w(i, j) = M(i, j);
  }
  return out;
}

py::array_t<double> matricesArray(const std::vector<Pose>& poses) {
  py::array_t<double> out({static_cast<py::ssize_t>(poses.size()), py::ssize_t(4), py::ssize_t(4)});
  auto w = out.mutable_unchecked<3>();
  for (std::size_t n = 0; n < poses.size(); ++n) {
    const Eigen::Matrix4d M = poses[n].matrix();
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) w(static_cast<py::ssize_t>(n), i, j) = M(i, j);
    }
  }
  return out;
}

/// nlohmann::json -> Python objects (dict, list, float, int, bool, str, None).
py::object toPython(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = toPython(it.value());
      return std::move(d);
    }
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& v : j) l.append(toPython(v));
      return std::move(l);
    }
    case nlohmann::json::value_t::string: {
      // Strings may quote bytes of a file or a message: decode with replacement, never raise.
      const std::string s = j.get<std::string>();
      return py::reinterpret_steal<py::object>(PyUnicode_DecodeUTF8(s.data(), static_cast<Py_ssize_t>(s.size()), "replace"));
    }
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    default: return py::none();
  }
}

asv::HandEyeSetup setupOf(bool eye_to_hand) { return eye_to_hand ? asv::HandEyeSetup::EyeToHand : asv::HandEyeSetup::EyeInHand; }

// ---- hand-eye -----------------------------------------------------------------------------------

struct PyHandEye {
  asv::HandEyeResult r;
  asv::HandEyeSetup setup;
  asv::HandEyeMethod method;
  asv::json::ViewIndices views;

  py::object pose(const char* name, bool eye_to_hand_name, bool is_x) const {
    if ((setup == asv::HandEyeSetup::EyeToHand) != eye_to_hand_name) {
      throw py::attribute_error(std::string(name) + ": not a result of this " +
                                (setup == asv::HandEyeSetup::EyeToHand ? "eye-to-hand (rMc, eMo)" : "eye-in-hand (eMc, rMo)") + " calibration");
    }
    return matrixArray(is_x ? r.X : r.F);
  }
  nlohmann::json json() const { return asv::json::handEye(r, setup, method, views); }
};

PyHandEye handEye(const py::handle& rMe_obj, const py::handle& cMo_obj, const std::string& method, bool eye_to_hand,
                  const std::string& noise_model, const std::optional<std::vector<int>>& indices) {
  const std::vector<Pose> rMe = posesFrom(rMe_obj, "rMe"), cMo = posesFrom(cMo_obj, "cMo");
  if (rMe.size() != cMo.size()) {
    throw InputError("rMe and cMo: " + std::to_string(rMe.size()) + " and " + std::to_string(cMo.size()) + " poses (they are paired by index)");
  }
  if (indices && indices->size() != rMe.size()) {
    throw InputError("indices: " + std::to_string(indices->size()) + " values for " + std::to_string(rMe.size()) + " views");
  }
  asv::HandEyeOptions o;
  o.method = asv::parseHandEyeMethod(method);
  o.noise_model = asv::parseHandEyeNoiseModel(noise_model);
  PyHandEye out{{}, setupOf(eye_to_hand), o.method, {}};
  if (indices) out.views.indices = *indices;
  {
    py::gil_scoped_release release;
    out.r = asv::calibrateHandEye(rMe, cMo, out.setup, o);
  }
  return out;
}

// ---- stereo -------------------------------------------------------------------------------------

py::tuple reconstruct(const asv::RigFile& rig, const py::handle& pixels_obj, const std::string& method, unsigned threads) {
  const py::array_t<double> px = floatArray(pixels_obj, "pixels", 2);
  if (px.shape(1) != 4) throw InputError("pixels: expected shape (N, 4) of (u1, v1, u2, v2), got (" + std::to_string(px.shape(0)) + ", " +
                                         std::to_string(px.shape(1)) + ")");
  if (px.strides(0) % static_cast<py::ssize_t>(sizeof(double)) != 0 || px.strides(1) % static_cast<py::ssize_t>(sizeof(double)) != 0 ||
      px.strides(0) < 0 || px.strides(1) < 0) {
    throw InputError("pixels: strides must be non-negative multiples of 8 bytes (use numpy.ascontiguousarray)");
  }
  const auto n = static_cast<std::size_t>(px.shape(0));
  const double* base = px.data();
  const std::size_t row = static_cast<std::size_t>(px.strides(0)) / sizeof(double), col = static_cast<std::size_t>(px.strides(1)) / sizeof(double);
  asv::BatchOptions o;
  o.stereo.method = asv::parseStereoMethod(method);
  o.threads = threads;
  py::array_t<double> points({static_cast<py::ssize_t>(n), py::ssize_t(3)});
  py::array_t<std::uint8_t> status(static_cast<py::ssize_t>(n));
  py::array_t<double> conditioning(static_cast<py::ssize_t>(n));
  asv::PixelPairsView in{base, base + col, base + 2 * col, base + 3 * col, n, row == 0 ? 1 : row};
  double* p = points.mutable_data();
  asv::PointsView out{p, p + 1, p + 2, status.mutable_data(), conditioning.mutable_data(), 3};
  {
    py::gil_scoped_release release;
    asv::reconstructBatch(rig.rig, in, out, o);
  }
  // A pixel that is not finite comes back as InvalidInput: name the first one (no separate pass
  // over the input).
  const std::uint8_t* st = status.data();
  const auto invalid = static_cast<std::uint8_t>(asv::PointStatus::InvalidInput);
  for (std::size_t i = 0; i < n; ++i) {
    if (st[i] != invalid) continue;
    for (std::size_t k = 0; k < 4; ++k) {
      if (!std::isfinite(base[i * row + k * col])) {
        throw InputError("pixels[" + std::to_string(i) + ", " + std::to_string(k) + "]: not a finite number");
      }
    }
  }
  return py::make_tuple(points, status, conditioning);
}

// ---- robot --------------------------------------------------------------------------------------

Eigen::VectorXd jointsAt(const py::array_t<double>& q, py::ssize_t n, bool stacked, std::size_t dof, const std::string& name) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(dof));
  for (std::size_t j = 0; j < dof; ++j) {
    v[static_cast<Eigen::Index>(j)] = stacked ? q.at(n, static_cast<py::ssize_t>(j)) : q.at(static_cast<py::ssize_t>(j));
    if (!std::isfinite(v[static_cast<Eigen::Index>(j)])) {
      throw InputError(name + (stacked ? "[" + std::to_string(n) + ", " : "[") + std::to_string(j) + "]: not a finite number");
    }
  }
  return v;
}

py::array_t<double> jointArray(const asv::ScrewChain& robot, const py::handle& q_obj, bool& stacked) {
  if (!py::isinstance<py::array>(q_obj)) throw InputError("q: expected a numpy array of float64 (rad)");
  const int ndim = py::reinterpret_borrow<py::array>(q_obj).ndim();
  if (ndim != 1 && ndim != 2) throw InputError("q: expected shape (dof,) or (N, dof), got " + std::to_string(ndim) + " dimensions");
  const py::array_t<double> q = floatArray(q_obj, "q", ndim);
  stacked = ndim == 2;
  const py::ssize_t dof = stacked ? q.shape(1) : q.shape(0);
  if (dof != static_cast<py::ssize_t>(robot.dof())) {
    throw InputError("q: " + std::to_string(dof) + " joint values for the " + std::to_string(robot.dof()) + "-joint robot");
  }
  return q;
}

py::array_t<double> fk(const asv::ScrewChain& robot, const py::handle& q_obj) {
  bool stacked = false;
  const py::array_t<double> q = jointArray(robot, q_obj, stacked);
  if (!stacked) return matrixArray(robot.forwardKinematics(jointsAt(q, 0, false, robot.dof(), "q")));
  std::vector<Pose> out;
  for (py::ssize_t n = 0; n < q.shape(0); ++n) out.push_back(robot.forwardKinematics(jointsAt(q, n, true, robot.dof(), "q")));
  return matricesArray(out);
}

py::array_t<double> jacobian(const asv::ScrewChain& robot, const py::handle& q_obj, const std::string& frame) {
  if (frame != "base" && frame != "tool") throw InputError("frame: '" + frame + "', expected 'base' or 'tool'");
  bool stacked = false;
  const py::array_t<double> q = jointArray(robot, q_obj, stacked);
  const auto one = [&](const Eigen::VectorXd& v) { return frame == "base" ? robot.jacobianBase(v) : robot.jacobianTool(v); };
  const auto dof = static_cast<py::ssize_t>(robot.dof());
  const py::ssize_t count = stacked ? q.shape(0) : 1;
  py::array_t<double> out = stacked ? py::array_t<double>({count, py::ssize_t(6), dof}) : py::array_t<double>({py::ssize_t(6), dof});
  double* w = out.mutable_data();
  for (py::ssize_t n = 0; n < count; ++n) {
    const auto J = one(jointsAt(q, n, stacked, robot.dof(), "q"));
    for (py::ssize_t i = 0; i < 6; ++i) {
      for (py::ssize_t j = 0; j < dof; ++j) w[(n * 6 + i) * dof + j] = J(i, j);
    }
  }
  return out;
}

// ---- LCM logs -----------------------------------------------------------------------------------

class LogReader {
 public:
  LogReader(const std::string& path, const std::string& channels) : path_(path) {
    if (!std::filesystem::is_regular_file(path)) throw InputError(path + ": no such LCM log file");
    try {
      channels_ = std::regex(channels);
    } catch (const std::regex_error& e) {
      throw InputError("channels: '" + channels + "' is not a regular expression (" + e.what() + ")");
    }
    log_ = std::make_unique<lcm::LogFile>(path, "r");
    if (!log_->good()) throw InputError(path + ": LCM cannot open it as a log");
  }
  py::tuple next() {
    for (;;) {
      const lcm::LogEvent* e = log_->readNextEvent();
      if (e == nullptr) throw py::stop_iteration();
      if (!std::regex_match(e->channel, channels_)) continue;
      const nlohmann::json j = asv::msg::messageJson(e->data, e->datalen);
      return py::make_tuple(e->timestamp, py::str(e->channel), toPython(j));
    }
  }

 private:
  std::string path_;
  std::regex channels_;
  std::unique_ptr<lcm::LogFile> log_;
};

}  // namespace

PYBIND11_MODULE(_asv, m) {
  m.doc() = "asv: hand-eye calibration, active stereo and kinematics (Kim, Lee, Shin 2004) over numpy arrays.";
  static py::exception<asv::InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<asv::DegenerateError> degenerate_error(m, "DegenerateError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const asv::InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const asv::DegenerateError& e) {
      PyErr_SetString(degenerate_error.ptr(), e.what());
    } catch (const asv::Error& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });

  m.def(
      "read_pose_pairs",
      [](const std::string& rMe_pattern, const std::string& cMo_pattern) {
        const asv::PosePairs p = asv::readPosePairs(rMe_pattern, cMo_pattern);
        return py::make_tuple(matricesArray(p.rMe), matricesArray(p.cMo), p.indices);
      },
      py::arg("rMe_pattern"), py::arg("cMo_pattern"),
      "Reads ViSP vpPoseVector YAML files paired by the integer in their names (one printf field, e.g.\n"
      "'DIR/pose_fPe_%d.yaml'; gaps allowed) -> (rMe, cMo, indices): two (N, 4, 4) float64 arrays of\n"
      "homogeneous matrices (m) and the file indices used, ascending. Raises InputError naming the file\n"
      "and field on any problem.");

  py::class_<PyHandEye>(m, "HandEyeResult", "A hand-eye calibration: AX = XB solved for X, with ViSP's residual check.")
      .def_property_readonly("eMc", [](const PyHandEye& h) { return h.pose("eMc", false, true); }, "camera in the hand (4, 4), eye-in-hand")
      .def_property_readonly("rMo", [](const PyHandEye& h) { return h.pose("rMo", false, false); }, "target in the robot base (4, 4), eye-in-hand")
      .def_property_readonly("rMc", [](const PyHandEye& h) { return h.pose("rMc", true, true); }, "camera in the robot base (4, 4), eye-to-hand")
      .def_property_readonly("eMo", [](const PyHandEye& h) { return h.pose("eMo", true, false); }, "target in the hand (4, 4), eye-to-hand")
      .def_property_readonly("residual_rotation_deg", [](const PyHandEye& h) { return h.r.residual_rotation_deg; },
                             "ViSP's mean residual: RMS over the views of the angle of each view's rMo (eMo) to their mean (deg)")
      .def_property_readonly("residual_translation_mm", [](const PyHandEye& h) { return h.r.residual_translation_mm; },
                             "the same for the translations (mm)")
      .def_property_readonly("pairs_used", [](const PyHandEye& h) { return h.r.pairs_used; }, "motion pairs used")
      .def_property_readonly("pairs_rejected", [](const PyHandEye& h) { return h.r.pairs_rejected; },
                             "motion pairs rejected (rotation below 2 deg or above 178 deg)")
      .def_property_readonly("noise", [](const PyHandEye& h) { return toPython(h.json()["noise"]); },
                             "the refinement's noise levels: {'rotation_deg', 'translation_mm', 'hand_rotation_deg'}")
      .def_property_readonly(
          "per_view",
          [](const PyHandEye& h) {
            py::array_t<double> rot(static_cast<py::ssize_t>(h.r.per_view.size())), tr(static_cast<py::ssize_t>(h.r.per_view.size()));
            for (std::size_t i = 0; i < h.r.per_view.size(); ++i) {
              rot.mutable_at(static_cast<py::ssize_t>(i)) = h.r.per_view[i].rotation_deg;
              tr.mutable_at(static_cast<py::ssize_t>(i)) = h.r.per_view[i].translation_mm;
            }
            py::dict d;
            d["rotation_deg"] = rot;
            d["translation_mm"] = tr;
            return d;
          },
          "each view's residual: {'rotation_deg': (N,), 'translation_mm': (N,)}")
      .def_property_readonly(
          "uncertainty", [](const PyHandEye& h) -> py::object {
            const nlohmann::json j = h.json();
            return j.contains("uncertainty") ? toPython(j["uncertainty"]) : py::none();
          },
          "1 sigma per axis of X and F ({'eMc': {'rotation_deg', 'translation_mm'}, 'rMo': ..., 'correlation',\n"
          "'warnings'}; rotations of theta-u(X_true^-1 X) in X's child frame, translations in its parent frame),\n"
          "from the refined problem's information matrix at the fitted noise levels; None without noise levels")
      .def_property_readonly(
          "noise_model", [](const PyHandEye& h) -> py::object {
            const nlohmann::json j = h.json();
            return j.contains("noise_model") ? toPython(j["noise_model"]) : py::none();
          },
          "the refined method's noise model: {'used', 'reason', 'scores'} (scores: auto's held-out\n"
          "comparison of the four models); None for the linear methods")
      .def("to_dict", [](const PyHandEye& h) { return toPython(h.json()); }, "the object `asv handeye --json` prints")
      .def("__repr__", [](const PyHandEye& h) {
        return "<asv.HandEyeResult " + std::string(asv::toString(h.method)) + ", residual " + std::to_string(h.r.residual_rotation_deg) +
               " deg / " + std::to_string(h.r.residual_translation_mm) + " mm>";
      });

  m.def("hand_eye", &handEye, py::arg("rMe"), py::arg("cMo"), py::arg("method") = "refined", py::arg("eye_to_hand") = false,
        py::arg("noise_model") = "auto", py::arg("indices") = py::none(),
        "Hand-eye calibration from (N, 4, 4) float64 robot poses rMe (hand in base) and target poses cMo\n"
        "(target in camera), paired by index. method: 'paper' (eq 14-17) | 'robust' | 'refined';\n"
        "noise_model: 'auto' | 'lever-arm' | 'isotropic' | 'rotation-first' | 'linear'. eye_to_hand: fixed camera, target on the\n"
        "hand (X = rMc, F = eMo). indices: the file indices (for to_dict's 'indices'). -> HandEyeResult.\n"
        "Raises InputError (bad arrays, naming the argument and index) or DegenerateError (too few views,\n"
        "parallel rotation axes).");

  m.def(
      "cross_validate_hand_eye",
      [](const py::handle& rMe_obj, const py::handle& cMo_obj, bool eye_to_hand, bool peers, double outlier_ratio,
         const std::string& noise_model, const std::optional<std::vector<int>>& indices) {
        const std::vector<Pose> rMe = posesFrom(rMe_obj, "rMe"), cMo = posesFrom(cMo_obj, "cMo");
        if (indices && indices->size() != rMe.size()) {
          throw InputError("indices: " + std::to_string(indices->size()) + " values for " + std::to_string(rMe.size()) + " views");
        }
        asv::CrossValidationOptions o;
        o.peers = peers;
        o.outlier_ratio = outlier_ratio;
        o.asv.noise_model = asv::parseHandEyeNoiseModel(noise_model);
        asv::CrossValidation cv;
        {
          py::gil_scoped_release release;
          cv = asv::crossValidateHandEye(rMe, cMo, setupOf(eye_to_hand), o);
        }
        return toPython(asv::json::crossValidation(cv, indices.value_or(std::vector<int>{})));
      },
      py::arg("rMe"), py::arg("cMo"), py::arg("eye_to_hand") = false, py::arg("peers") = true, py::arg("outlier_ratio") = 4.0,
      py::arg("noise_model") = "auto", py::arg("indices") = py::none(),
      "Held-out validation: each view left out in turn, its target pose cMo predicted from its robot pose\n"
      "by every method's solution of the others (asv refined with its own and with an averaged fixed pose,\n"
      "asv robust and paper, and with peers=True ViSP and OpenCV's seven). -> the dict of `asv handeye\n"
      "--cross-validate --json`'s 'cross_validation': 'rows' (per method: 'median', 'per_view'), 'outliers'\n"
      "(views whose held-out error is above outlier_ratio x the others' median), 'outlier_score'.");

  m.def(
      "hand_eye_verdict",
      [](const py::handle& rMe_obj, const py::handle& cMo_obj, bool eye_to_hand, const std::optional<std::vector<int>>& indices) {
        const std::vector<Pose> rMe = posesFrom(rMe_obj, "rMe"), cMo = posesFrom(cMo_obj, "cMo");
        const asv::HandEyeSetup setup = setupOf(eye_to_hand);
        asv::HandEyeVerdict v;
        {
          py::gil_scoped_release release;
          const asv::HandEyeResult r = asv::calibrateHandEye(rMe, cMo, setup);
          asv::CrossValidationOptions o;
          o.peers = false;
          std::optional<asv::CrossValidation> cv;
          if (rMe.size() >= 4) cv = asv::crossValidateHandEye(rMe, cMo, setup, o);
          v = asv::handEyeVerdict(r, setup, rMe.size(), cv ? &*cv : nullptr, indices.value_or(std::vector<int>{}));
        }
        py::dict d;
        d["precise"] = v.precise;
        d["add_views"] = v.add_views;
        d["weakest_direction"] = std::vector<double>{v.weakest.x(), v.weakest.y(), v.weakest.z()};
        py::list excite;
        for (const Eigen::Vector3d& e : v.excite) excite.append(std::vector<double>{e.x(), e.y(), e.z()});
        d["rotate_about"] = excite;
        d["lines"] = v.lines;
        return d;
      },
      py::arg("rMe"), py::arg("cMo"), py::arg("eye_to_hand") = false, py::arg("indices") = py::none(),
      "What `asv handeye` prints as its verdict, for the default refined solve: {'precise', 'add_views',\n"
      "'weakest_direction' (X's least determined direction in X's parent frame), 'rotate_about' (two axes\n"
      "across it the next views should rotate the hand about), 'lines' (the sentences)}.");

  m.def(
      "compare",
      [](const py::handle& rMe_obj, const py::handle& cMo_obj, const py::object& true_eMc, bool eye_to_hand, int repeat) {
        const std::vector<Pose> rMe = posesFrom(rMe_obj, "rMe"), cMo = posesFrom(cMo_obj, "cMo");
        std::optional<Pose> truth;
        if (!true_eMc.is_none()) truth = poseFromObject(true_eMc, "true_eMc");
        std::vector<asv::MethodRun> runs;
        {
          py::gil_scoped_release release;
          runs = asv::compareHandEye(rMe, cMo, setupOf(eye_to_hand), repeat, truth);
        }
        py::list out;
        for (const asv::MethodRun& r : runs) out.append(toPython(asv::json::methodRun(r, setupOf(eye_to_hand))));
        return out;
      },
      py::arg("rMe"), py::arg("cMo"), py::arg("true_eMc") = py::none(), py::arg("eye_to_hand") = false, py::arg("repeat") = 5,
      "Every hand-eye solver on the same data: asv's three, ViSP's vpHandEyeCalibration, OpenCV's five\n"
      "calibrateHandEye and two calibrateRobotWorldHandEye methods. -> a list of dicts with the fields\n"
      "of `asv compare --json` ('method', 'ok', 'time_us', 'eMc' or 'rMc', 'residual', 'error' when\n"
      "true_eMc (4, 4) is given, 'note' when a method failed). repeat: solves per method for the timing.");

  py::class_<asv::RigFile>(m, "StereoRig", "Two cameras and c2Mc1 (camera-1 coordinates into camera 2), as in a rig file.")
      .def_static("load", &asv::loadRig, py::arg("path"),
                  "Reads a rig YAML (camera1, camera2, c2Mc1, optional eMc1 / eMc2). Raises InputError naming the\n"
                  "file and field, DegenerateError for a zero baseline.")
      .def_property_readonly("c2Mc1", [](const asv::RigFile& r) { return matrixArray(r.rig.c2Mc1()); }, "(4, 4), m")
      .def("reconstruct", &reconstruct, py::arg("pixels"), py::arg("method") = "auto", py::arg("threads") = 1,
           "3D points in camera 1 from an (N, 4) float64 array of distorted pixel pairs (u1, v1, u2, v2),\n"
           "ViSP's pixel convention. method: 'paper' (eq 21) | 'lsq' | 'optimal' | 'auto'; threads: 1 or 2.\n"
           "The input is read in place (any row stride) and the GIL is released. -> (points (N, 3) m,\n"
           "status (N,) uint8 indexing asv.POINT_STATUS, conditioning (N,) in [0, 1]: eq 21's depth\n"
           "sensitivity relative to the least-squares depth, 0 on its singular plane).");

  py::tuple statuses(6);
  for (int s = 0; s < 6; ++s) statuses[static_cast<std::size_t>(s)] = py::str(asv::toString(static_cast<asv::PointStatus>(s)));
  m.attr("POINT_STATUS") = statuses;

  py::class_<asv::ScrewChain>(m, "Robot", "A serial arm described by screw axes (the paper's eq 2).")
      .def_static("load", &asv::loadRobot, py::arg("path"), "Reads a robot YAML (config/robots/*.yaml); InputError naming the field.")
      .def_property_readonly("dof", &asv::ScrewChain::dof, "number of joints")
      .def("fk", &fk, py::arg("q"),
           "Forward kinematics rMe: q (dof,) rad -> (4, 4); q (N, dof) -> (N, 4, 4). InputError for a wrong\n"
           "shape or dtype or a value that is not finite, naming the index.")
      .def("jacobian", &jacobian, py::arg("q"), py::arg("frame") = "base",
           "Geometric Jacobian (6, dof) of the tool: rows (v, omega) of the tool origin; frame 'base'\n"
           "(expressed in {R}) or 'tool' (in the tool frame, ViSP's eJe). q (N, dof) gives (N, 6, dof).");

  m.def(
      "stereo_calibrate",
      [](const std::string& left, const std::string& right, const std::string& target, const std::string& model, const std::string& corners,
         bool no_k3, bool cross_validate) {
        using namespace asv;
        const TargetSpec spec = parseTargetSpec(target);
        const StereoImageSet set = loadStereoPairs(left, right, spec, parseChessboardCorners(corners));
        StereoCalibrationOptions o = stereoOptionsFor(set);
        o.model = parseDistortionModel(model, "model");
        o.estimate_k3 = !no_k3;
        const StereoCalibration c = calibrateStereo(set.views, o);
        const OpenCvStereoCalibration cv = openCvStereoCalibrate(viewsAsUsed(set.views, c), o);
        nlohmann::json j = json::stereoCalibration(c);
              j["pairs_skipped"] = json::pairNotes(set.skipped);
        j["opencv"] = json::openCvStereo(cv);
        if (cross_validate) j["cross_validation"] = json::stereoCrossValidation(crossValidateStereo(viewsAsUsed(set.views, c), o, targetEdge(spec), true));
        return toPython(j);
      },
      py::arg("left"), py::arg("right"), py::arg("target"), py::arg("model") = "brown_conrady", py::arg("corners") = "sb",
      py::arg("no_k3") = false, py::arg("cross_validate") = false,
      "Calibrates a stereo pair from its own image pairs (printf patterns 'DIR/left%02d.jpg', the same\n"
      "indices), as `asv stereo-calibrate --json`: a dict with camera1, camera2 (fx, fy, u0, v0, distortion),\n"
      "c2Mc1, baseline_mm, reprojection_rms_px [cam1, cam2], uncertainty (1 sigma), per_pair, pairs_skipped,\n"
      "refused, opencv (cv::stereoCalibrate on the same corners) and, with cross_validate, each pair held out.");

  m.def(
      "track",
      [](const std::string& source, const std::optional<std::string>& camera, const std::string& target, int ahead,
         const std::optional<std::string>& source2, const std::optional<std::string>& rig, double max_skew_ms, bool whole_images, const std::string& filter) {
        using namespace asv;
        FootageRequest request{source, camera.value_or(""), source2.value_or(""), rig.value_or(""), target, {}, max_skew_ms * 1e-3, {}};
        request.options.ahead = ahead;
        request.options.region = !whole_images;
        request.options.filter = footageFilter(parseMotionModel(filter));
        nlohmann::json out;
        {
          py::gil_scoped_release release;
          out = json::footageRun(runFootage(request), ahead);
        }
        return toPython(out);
      },
      py::arg("source"), py::arg("camera") = py::none(), py::arg("target") = "", py::arg("ahead") = 3, py::arg("source2") = py::none(),
      py::arg("rig") = py::none(), py::arg("max_skew_ms") = 10.0, py::arg("whole_images") = false, py::arg("filter") = "imm",
      "Follows a target through real frames, as `asv track --json`: source 'images:PATTERN[?fps=F]',\n"
      "'video:FILE', 'v4l2:/dev/videoN' or 'dc1394:GUID'; camera any camera file asv reads (one camera), or\n"
      "source2 and rig (two cameras paired by time within max_skew_ms); target 'chessboard:COLSxROWS:SQUARE_M'\n"
      "or 'apriltag:36h11:SIZE_M[:ID]'; whole_images: every frame searched whole, not first about the target's\n"
      "last place; filter 'cv', 'ca' or 'imm' (the motion model). -> {'frames': [{'index', 't_s', 'detected', 'stereo', 'cMo',\n"
      "'cMo_filtered', 'cMo_predicted', 'cMo_predicted_ahead', ...}], 'summary': {...}}.");

  py::class_<LogReader>(m, "LcmLogReader", "Iterator over an LCM log: (utime, channel, message dict).")
      .def("__iter__", [](LogReader& r) -> LogReader& { return r; })
      .def("__next__", &LogReader::next);
  m.def(
      "read_lcm_log", [](const std::string& path, const std::string& channels) { return std::make_unique<LogReader>(path, channels); },
      py::arg("path"), py::arg("channels") = ".*",
      "Iterates over an LCM log file (lcm-logger's format, asv sim --lcm-url file://...) -> (utime, channel,\n"
      "dict) for each event whose channel matches the regular expression `channels` (whole name). The\n"
      "dict is asv's schema-checked decoding (the fields of `asv echo`); a malformed message comes back\n"
      "as {'type', 'error', 'bytes'} and the iteration goes on. utime is the log's receive timestamp (us).");
}
