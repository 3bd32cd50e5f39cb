// SPDX-License-Identifier: GPL-2.0-or-later
// asv stereo-calibrate: a stereo pair calibrated from its own image pairs, beside OpenCV's
// stereoCalibrate on the same corners.
#include <cstdio>
#include <iostream>

#include "camera/camera_formats.h"
#include "camera/camera_io.h"
#include "common.h"
#include "report/stereo_report.h"
#include "geometry/error.h"
#include "servo/stereo_images.h"
#include "stereo/rig_io.h"

namespace asv::app {
namespace {

struct Options {
  std::string left, right, target, camera1, camera2, output_rig, output_kalibr, output_opencv, report, corners = "sb", model = "brown_conrady";
  bool no_k3 = false, cross_validate = false;
  double outlier_ratio = 4.0;
};

void printText(const nlohmann::json& j) {
  const auto& c1 = j["camera1"];
  const auto& c2 = j["camera2"];
  std::printf("pairs used %zu, skipped %zu, refused %zu\n", j["per_pair"].size(), j["pairs_skipped"].size(), j["refused"].size());
  for (const auto& s : j["pairs_skipped"]) std::printf("  skipped %d (%s): %s\n", s["index"].get<int>(), s["label"].get<std::string>().c_str(), s["reason"].get<std::string>().c_str());
  for (const auto& s : j["refused"]) std::printf("  refused %d (%s): %s\n", s["index"].get<int>(), s["label"].get<std::string>().c_str(), s["reason"].get<std::string>().c_str());
  for (const auto* c : {&c1, &c2}) {
    std::printf("camera%d: fx %.3f fy %.3f u0 %.3f v0 %.3f px, %s %s\n", c == &c1 ? 1 : 2, (*c)["fx"].get<double>(), (*c)["fy"].get<double>(),
                (*c)["u0"].get<double>(), (*c)["v0"].get<double>(), (*c)["distortion"]["model"].get<std::string>().c_str(),
                (*c)["distortion"]["coefficients"].dump().c_str());
  }
  const auto& u = j["uncertainty"];
  std::printf("c2Mc1: t = %s m, theta-u = %s rad\n", j["c2Mc1"]["translation_m"].dump().c_str(), j["c2Mc1"]["theta_u_rad"].dump().c_str());
  std::printf("baseline %.3f mm (1 sigma %.3f mm); reprojection RMS %.4f / %.4f px (joint %.4f)\n", j["baseline_mm"].get<double>(),
              u["baseline_mm"].get<double>(), j["reprojection_rms_px"][0].get<double>(), j["reprojection_rms_px"][1].get<double>(),
              j["joint_rms_px"].get<double>());
  std::printf("OpenCV stereoCalibrate on the same corners: baseline %.3f mm, RMS %.4f px\n", j["opencv"]["baseline_mm"].get<double>(),
              j["opencv"]["reprojection_rms_px"].get<double>());
  std::printf("per pair (RMS px, cam1 / cam2):\n");
  for (const auto& p : j["per_pair"]) {
    std::printf("  %3d %-28s %.3f / %.3f%s%s\n", p["index"].get<int>(), p["label"].get<std::string>().c_str(), p["rms1_px"].get<double>(),
                p["rms2_px"].get<double>(), p["outlier"].get<bool>() ? "  probable outlier" : "", p["reordered"].get<bool>() ? "  (right corners re-ordered)" : "");
  }
  if (j.contains("cross_validation")) {
    const auto& cv = j["cross_validation"];
    std::printf("held out (square edge RMS vs the target, mm): median %.3f, worst %.3f; OpenCV on the same folds: median %.3f, worst %.3f\n",
                cv["median_square_edge_rms_mm"].get<double>(), cv["worst_square_edge_rms_mm"].get<double>(),
                cv["opencv_median_square_edge_rms_mm"].get<double>(), cv["opencv_worst_square_edge_rms_mm"].get<double>());
  }
}

StereoCalibrationOptions solveOptions(const Options& o, const StereoImageSet& set) {
  StereoCalibrationOptions s = stereoOptionsFor(set);
  s.model = parseDistortionModel(o.model, "--model");
  s.estimate_k3 = !o.no_k3;
  if (!o.camera1.empty()) s.camera1 = readCamera(o.camera1);
  if (!o.camera2.empty()) s.camera2 = readCamera(o.camera2);
  s.outlier_ratio = o.outlier_ratio;
  return s;
}

int run(const Options& o, bool json) {
  const TargetSpec spec = parseTargetSpec(o.target);
  const StereoImageSet set = loadStereoPairs(o.left, o.right, spec, parseChessboardCorners(o.corners));
  if (set.views.size() < 3) {
    std::string why;
    for (const PairNote& s : set.skipped) why += "\n  " + std::to_string(s.index) + " (" + s.label + "): " + s.reason;
    throw InputError("stereo-calibrate: " + std::to_string(set.views.size()) + " usable pairs (need at least 3); skipped:" + why);
  }
  const StereoCalibrationOptions so = solveOptions(o, set);
  const StereoCalibration c = calibrateStereo(set.views, so);
  const std::vector<StereoView> used = viewsAsUsed(set.views, c);
  const OpenCvStereoCalibration cv = openCvStereoCalibrate(used, so);  // the same corners
  nlohmann::json j = json::stereoCalibration(c);
  j["pairs_skipped"] = json::pairNotes(set.skipped);
  j["target"] = o.target;
  j["corners"] = o.corners;
  j["opencv"] = json::openCvStereo(cv);
  std::vector<HeldOutPair> folds;
  if (o.cross_validate || !o.report.empty()) folds = crossValidateStereo(used, so, targetEdge(spec), true);
  if (!folds.empty()) j["cross_validation"] = json::stereoCrossValidation(folds);
  if (!o.report.empty()) report::writeStereoReport(o.report, c, used, folds, j);
  const StereoRig rig(c.camera1, c.camera2, c.c2Mc1);
  if (!o.output_rig.empty()) saveRig(o.output_rig, {rig, std::nullopt, std::nullopt});
  if (!o.output_kalibr.empty()) writeKalibrCamchain(o.output_kalibr, c.camera1, c.camera2, c.c2Mc1);
  if (!o.output_opencv.empty()) {
    writeOpenCvCamera(o.output_opencv + "_camera1.yml", c.camera1);
    writeOpenCvCamera(o.output_opencv + "_camera2.yml", c.camera2);
  }
  if (json) printJson(j);
  else printText(j);
  return 0;
}
}  // namespace

void addStereoCalibrate(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  auto o = std::make_shared<Options>();
  state->app = root.add_subcommand("stereo-calibrate", "Calibrate a stereo pair (both cameras and c2Mc1) from its own image pairs of a chessboard or AprilGrid");
  CLI::App* a = state->app;
  a->add_option("--left", o->left, "Camera 1 images, a printf pattern with one integer field (e.g. 'DIR/left%02d.jpg')")->required();
  a->add_option("--right", o->right, "Camera 2 images, the same indices")->required();
  a->add_option("--target", o->target, "chessboard:COLSxROWS:SQUARE_M | aprilgrid:COLSxROWS:TAG_M:SPACING | aprilgrid:KALIBR.yaml")->required();
  a->add_option("--camera1", o->camera1, "Camera 1 file (any format asv reads): its intrinsics and lens held fixed");
  a->add_option("--camera2", o->camera2, "Camera 2 file: its intrinsics and lens held fixed");
  a->add_option("--model", o->model, "Lens model: brown_conrady (k1 k2 p1 p2 k3) | rational (k1-k6, p1, p2) | none")
      ->check(CLI::IsMember({"brown_conrady", "rational", "none"}))
      ->capture_default_str();
  a->add_flag("--no-k3", o->no_k3, "brown_conrady with k3 held at 0 (what Kalibr's radtan holds)");
  a->add_option("--corners", o->corners, "Chessboard corners: sb (sector-based, scaled refinement) | classic (OpenCV's sample)")
      ->check(CLI::IsMember({"sb", "classic"}))
      ->capture_default_str();
  a->add_option("--outlier-ratio", o->outlier_ratio, "A pair is a probable outlier above this many times the median pair's RMS")->capture_default_str();
  a->add_flag("--cross-validate", o->cross_validate, "Leave each pair out, calibrate on the rest, reconstruct it (asv and OpenCV on the same folds)");
  a->add_option("--report", o->report, "Write DIR/report.md with residual fields, per-pair bars and the worst held-out board (implies --cross-validate)");
  a->add_option("--output-rig", o->output_rig, "Write the rig YAML (camera1 = left, camera2 = right, c2Mc1)");
  a->add_option("--output-kalibr", o->output_kalibr, "Write a Kalibr camchain YAML (needs --no-k3 or --model none)");
  a->add_option("--output-opencv", o->output_opencv, "Write PREFIX_camera1.yml and PREFIX_camera2.yml (OpenCV FileStorage)");
  a->add_flag("--json", state->json, "Print one JSON object");
  state->run = [state, o]() { return run(*o, state->json); };
  out.push_back(std::move(cmd));
}

}  // namespace asv::app
