// SPDX-License-Identifier: GPL-2.0-or-later
// asv calibrate-sim: the simulated calibration run (AprilGrid views by both cameras -> poses ->
// hand-eye -> rig), with its error against the true rig.
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>

#include "common.h"
#include "geometry/error.h"
#include "paper/active_hemisphere.h"
#include "sim/rig_calibration.h"
#include "stereo/rig_io.h"
#include "geometry/units.h"

namespace asv::app {

nlohmann::json rigCalibrationJson(const RigCalibrationResult& r) {
  const auto err = json::poseError;
  return {{"eMc1", json::pose(r.eMc1)},
          {"eMc2", json::pose(r.eMc2)},
          {"c2Mc1", json::pose(r.c2Mc1)},
          {"error", {{"eMc1", err(r.error_eMc1)}, {"eMc2", err(r.error_eMc2)}, {"c2Mc1", err(r.error_c2Mc1)}}},
          {"views_used", r.views_used},
          {"views_unreachable", r.views_unreachable},
          {"views_unseen", r.views_unseen},
          {"reprojection_rms_px", {r.reprojection_rms_px[0], r.reprojection_rms_px[1]}},
          {"hand_eye_residual", {{"camera1", {{"rotation_deg", r.hand_eye1.residual_rotation_deg}, {"translation_mm", r.hand_eye1.residual_translation_mm}}},
                                 {"camera2", {{"rotation_deg", r.hand_eye2.residual_rotation_deg}, {"translation_mm", r.hand_eye2.residual_translation_mm}}}}}};
}

nlohmann::json jointCalibrationJson(const std::vector<JointCalibrationResult>& results) {
  nlohmann::json a = nlohmann::json::array();
  for (const JointCalibrationResult& r : results) {
    nlohmann::json j = json::jointAxisFit(r.fit);
    j["camera"] = r.camera;
    j["joint"] = r.joint;
    j["views_unseen"] = r.views_unseen;
    j["error"] = {{"axis_deg", r.error.direction_rad * kDegPerRad}, {"point_mm", r.error.point_m * 1e3},
                  {"zero_offset_deg", r.zero_offset_error_rad * kDegPerRad}};
    a.push_back(j);
  }
  return a;
}

nlohmann::json activeRigJson(const ActiveRigCalibrationResult& r) {
  const auto err = json::poseError;
  const ActiveRigRefinement& f = r.refinement;
  return {{"eMc1", json::pose(r.eMc1)},
          {"eMc2", json::pose(r.eMc2)},
          {"error", {{"eMc1", err(r.error_eMc1)}, {"eMc2", err(r.error_eMc2)}, {"c2Mc1", err(r.error_c2Mc1)}}},
          {"views", f.views},
          {"points", f.points},
          {"parameters", f.parameters},
          {"iterations", f.iterations},
          {"converged", f.converged},
          {"camera2_zero_refined", f.camera2_zero_refined},
          {"zero_offsets_refined", {f.offsets_refined[0], f.offsets_refined[1]}},
          {"reprojection_rms_normalised", {{"before", f.rms_before}, {"after", f.rms_after}, {"camera1", f.rms_after_camera[0]}, {"camera2", f.rms_after_camera[1]}}}};
}

nlohmann::json hemisphereJson(const paper::ActiveHemisphereResult& r) {
  const auto err = json::poseError;
  const auto deg = [](const Eigen::VectorXd& v) {
    nlohmann::json a = nlohmann::json::array();
    for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i] * kDegPerRad);
    return a;
  };
  const auto one = [&](const paper::JointSettingReconstruction& s) {
    return nlohmann::json{{"camera1_joints_deg", deg(s.theta1_rad)}, {"camera2_joints_deg", deg(s.theta2_rad)},
                          {"max_error_mm", s.max_error_m * 1e3},      {"fixed_rig_max_error_mm", s.fixed_max_error_m * 1e3},
                          {"ratio", s.ratio},                          {"not_ok", s.not_ok},
                          {"turned_fixed_rig_max_error_mm", s.turned_max_error_m * 1e3}, {"turned_ratio", s.turned_ratio},
                          {"fixed_rig_c2Mc1_error", err(s.fixed_c2Mc1_error)},
                          {"outside_images", s.outside_images},       {"error", {{"eMc1", err(s.eMc1_error)}, {"c2Mc1", err(s.c2Mc1_error)}}}};
  };
  nlohmann::json settings = nlohmann::json::array();
  for (const paper::JointSettingReconstruction& s : r.settings) settings.push_back(one(s));
  return {{"points", r.points}, {"fixed_rig", one(r.fixed)}, {"settings", settings}, {"worst_max_error_mm", r.worst_max_error_m * 1e3}, {"worst_ratio", r.worst_ratio}, {"worst_turned_ratio", r.worst_turned_ratio}};
}

namespace {

struct CalibrateSimOptions {
  std::string config = defaultConfig("scenario/default.yaml");
  std::string grid = "aprilgrid:6x6:0.04:0.3";
  int views = 15;
  std::uint64_t seed = 1;
  double noise_sigma = 1.0;
  std::string rig_out;
  int joint_settings = JointCalibrationOptions().settings;
  double joint_span_deg = JointCalibrationOptions().span_deg;
  std::string paper_config = defaultConfig("paper/reference.yaml");
  int hemisphere_settings = 10;
  bool exact_encoders = false;
  int readings_per_view = JointCalibrationOptions().readings_per_view;
  bool refine_together = false;
  ActiveRigOptions together;
};

void addCalibrateSimOptions(CLI::App* app, CalibrateSimOptions& o) {
  app->add_option("--config", o.config, "Scenario YAML (robot, cameras, TRUE rig, where the target is)")->capture_default_str();
  app->add_option("--target", o.grid, "aprilgrid:COLSxROWS:TAG_M:SPACING or aprilgrid:KALIBR.yaml")->capture_default_str();
  app->add_option("--views", o.views, "Robot poses to take views from")->capture_default_str();
  app->add_option("--seed", o.seed, "Seed of the views and the image noise")->capture_default_str();
  app->add_option("--noise-sigma", o.noise_sigma, "Gaussian image noise (gray levels)")->capture_default_str();
  app->add_option("--output-rig", o.rig_out, "Write the calibrated rig (lib/stereo's rig file, eMc1/eMc2 beside)");
  app->add_option("--joint-settings", o.joint_settings,
                         "Active cameras: settings of each camera joint (odd; the middle one is the kinematic zero)")
      ->capture_default_str()
      ->check(CLI::Range(3, 201));
  app->add_option("--joint-span-deg", o.joint_span_deg, "Active cameras: each joint turned over +-this (at most 80 % of its limits)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 90.0));
  app->add_option("--readings-per-view", o.readings_per_view,
                         "Active cameras: encoder readings averaged per calibration view (the joint at rest)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app->add_option("--hemisphere-settings", o.hemisphere_settings,
                         "Active cameras: joint settings at which the paper's hemisphere is reconstructed with the calibrated joints (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app->add_flag("--exact-encoders", o.exact_encoders,
                       "Active cameras: read the joints without encoder noise at the hemisphere's settings (what the joint calibration alone costs)");
  CLI::Option* together_flag = app->add_flag("--refine-together", o.refine_together,
                       "Active cameras: then refine all the joints together on every view of both cameras (the other camera looks at each "
                       "joint's views too); measured no better than each joint alone (docs/active.md, section 4)");
  app->add_flag("--refine-camera2-zero", o.together.refine_camera2_zero,
                       "Active cameras, with --refine-together: refine eMc2(0) too (default: eq 18's, held)")
      ->needs(together_flag);
  app->add_flag("--refine-zero-offsets", o.together.refine_zero_offsets,
                       "Active cameras, with --refine-together: refine the zero offsets too (default: the readings at the zero, held)")
      ->needs(together_flag);
  app->add_option("--paper-config", o.paper_config, "Active cameras: the paper's set-up whose hemisphere is reconstructed")->capture_default_str();
}

/// Active cameras: each joint calibrated, the rig refined together if asked, the paper's
/// hemisphere reconstructed; their JSON into j.
paper::ActiveCalibrationRun calibrateActive(const Scenario& sc, const RigCalibrationResult& r, const CalibrateSimOptions& o, const TargetSpec& grid,
                                            std::vector<ActiveRigView>& views, const paper::ReferenceSetup* paper_setup, nlohmann::json& j) {
  paper::ActiveCalibrationOptions ao;
  ao.joints.grid = grid;
  ao.joints.seed = o.seed;
  ao.joints.settings = o.joint_settings;
  ao.joints.span_deg = o.joint_span_deg;
  ao.joints.readings_per_view = o.readings_per_view;
  ao.joints.render.noise_sigma = o.noise_sigma;
  ao.refine_together = o.refine_together;
  ao.together = o.together;
  ao.hemisphere_settings = o.hemisphere_settings;
  ao.exact_encoders = o.exact_encoders;
  const paper::ActiveCalibrationRun run = paper::calibrateActiveCamerasInSimulation(sc, r, ao, views, paper_setup);
  j["camera_joints"] = jointCalibrationJson(run.joints);
  if (run.together) {
    j["camera_joints_alone"] = jointCalibrationJson(run.together->alone);
    j["active_rig"] = activeRigJson(*run.together);
  }
  if (run.hemisphere) j["hemisphere"] = hemisphereJson(*run.hemisphere);
  return run;
}

void printCalibrateSim(const RigCalibrationResult& r, const nlohmann::json& j, const CalibrateSimOptions& o, const std::vector<JointCalibrationResult>& joints,
                       const std::optional<paper::ActiveHemisphereResult>& hemisphere) {
  std::cout << std::setprecision(4) << "views used " << r.views_used << " of " << o.views << " (" << r.views_unreachable
            << " unreachable, " << r.views_unseen << " not seen by both cameras); reprojection RMS " << r.reprojection_rms_px[0]
            << " / " << r.reprojection_rms_px[1] << " px\n";
  for (const char* k : {"eMc1", "eMc2", "c2Mc1"}) {
    std::cout << "  " << k << " error: " << j["error"][k]["rotation_deg"].get<double>() << " deg, "
              << j["error"][k]["translation_mm"].get<double>() << " mm\n";
  }
  for (const JointCalibrationResult& jr : joints) {
    std::cout << "  camera " << jr.camera << " joint " << jr.joint << " (" << jr.fit.views << " views): axis error "
              << jr.error.direction_rad * kDegPerRad << " deg, point " << jr.error.point_m * 1e3 << " mm, zero offset "
              << jr.zero_offset_error_rad * kDegPerRad << " deg\n";
  }
  if (j.contains("active_rig")) {
    const nlohmann::json& e = j["active_rig"]["error"];
    std::cout << "  refined together on " << j["active_rig"]["views"].get<int>() << " views: eMc1(0) error "
              << e["eMc1"]["rotation_deg"].get<double>() << " deg, " << e["eMc1"]["translation_mm"].get<double>() << " mm; c2Mc1(0) "
              << e["c2Mc1"]["rotation_deg"].get<double>() << " deg, " << e["c2Mc1"]["translation_mm"].get<double>() << " mm\n";
  }
  if (hemisphere) {
    std::cout << "  the paper's hemisphere (" << hemisphere->points << " points): max error " << hemisphere->fixed.max_error_m * 1e3
              << " mm with the fixed rig, " << hemisphere->worst_max_error_m * 1e3 << " mm at the worst of " << hemisphere->settings.size()
              << " joint settings; against the fixed rig at each setting, at most " << hemisphere->worst_ratio << "x\n";
  }
  if (!o.rig_out.empty()) std::cout << "rig: " << o.rig_out << "\n";
}

}  // namespace

void addCalibrateSim(CLI::App& root, std::vector<std::unique_ptr<Subcommand>>& out) {
  auto cmd = std::make_unique<Subcommand>();
  auto* state = cmd.get();
  auto opt = std::make_shared<CalibrateSimOptions>();
  state->app = root.add_subcommand("calibrate-sim", "Simulated calibration: AprilGrid views by both cameras -> poses -> hand-eye -> rig, error vs the truth");
  addCalibrateSimOptions(state->app, *opt);
  state->app->add_flag("--json", state->json, "Print the result as JSON");
  state->run = [state, opt]() {
    // Only the truth is needed: the scenario's own calibration block (if any) is not run.
    const Scenario sc = loadScenario(opt->config);
    RigCalibrationOptions o;
    o.grid = parseTargetSpec(opt->grid);
    if (o.grid.kind != TargetSpec::Kind::AprilGrid) throw InputError("--target '" + opt->grid + "': an AprilGrid (aprilgrid:...)");
    if (opt->views < 3 || opt->views > 1000) throw InputError("--views " + std::to_string(opt->views) + ": expected 3..1000");
    if (!(opt->noise_sigma >= 0 && opt->noise_sigma <= 50)) throw InputError("--noise-sigma: expected 0..50 gray levels");
    o.views = opt->views;
    o.seed = opt->seed;
    o.render.noise_sigma = opt->noise_sigma;
    o.render.seed = opt->seed;
    // The paper's set-up is read first: a bad file fails before seconds of calibration.
    std::optional<paper::ReferenceSetup> paper_setup;
    if (sc.active && opt->hemisphere_settings > 0) paper_setup = paper::loadReferenceSetup(opt->paper_config);
    std::vector<ActiveRigView> views;  // active cameras: every view, for the refinement of the whole rig
    const RigCalibrationResult r = calibrateRigInSimulation(sc, o, sc.active && opt->refine_together ? &views : nullptr);
    if (!opt->rig_out.empty()) saveRig(opt->rig_out, makeRigFile(sc.camera1, sc.camera2, r.eMc1, r.eMc2));
    nlohmann::json j = rigCalibrationJson(r);
    std::vector<JointCalibrationResult> joints;
    std::optional<paper::ActiveHemisphereResult> hemisphere;
    if (sc.active) {
      const paper::ActiveCalibrationRun run = calibrateActive(sc, r, *opt, o.grid, views, paper_setup ? &*paper_setup : nullptr, j);
      joints = run.joints;
      hemisphere = run.hemisphere;
    }
    if (state->json) printJson(j);
    else printCalibrateSim(r, j, *opt, joints, hemisphere);
    return 0;
  };
  out.push_back(std::move(cmd));
}

}  // namespace asv::app
