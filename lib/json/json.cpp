// SPDX-License-Identifier: GPL-2.0-or-later
#include "json/json.h"

#include <algorithm>
#include <cmath>

#include "geometry/units.h"

namespace asv::json {

nlohmann::json pose(const Pose& p) {
  const Quaternion q = p.q.canonical();
  const Eigen::Vector3d tu = q.toRotationVector();
  return {{"translation_m", {p.t.x(), p.t.y(), p.t.z()}},
          {"quaternion_wxyz", {q.w, q.x, q.y, q.z}},
          {"theta_u_rad", {tu.x(), tu.y(), tu.z()}}};
}

nlohmann::json camera(const CameraModel& c) {
  nlohmann::json d = {{"model", toString(c.distortionModel())}};
  if (c.distortionModel() == DistortionModel::Paper) d["k_px2"] = c.k();
  const Eigen::VectorXd k = c.lens().coefficients();
  d["coefficients"] = std::vector<double>(k.data(), k.data() + k.size());
  return {{"fx", c.fx()}, {"fy", c.fy()}, {"u0", c.u0()}, {"v0", c.v0()}, {"width", c.width()}, {"height", c.height()}, {"distortion", d}};
}

namespace {
nlohmann::json vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json intrinsicsSigma(const IntrinsicsSigma& s) {
  return {{"fx", s.fx}, {"fy", s.fy}, {"u0", s.u0}, {"v0", s.v0},
          {"distortion", std::vector<double>(s.distortion.data(), s.distortion.data() + s.distortion.size())}};
}
}  // namespace

nlohmann::json stereoCalibration(const StereoCalibration& c) {
  nlohmann::json pairs = nlohmann::json::array();
  for (const StereoPairResult& p : c.pairs) {
    pairs.push_back({{"index", p.index}, {"label", p.label}, {"rms_px", p.rms_px}, {"rms1_px", p.rms1_px}, {"rms2_px", p.rms2_px},
                     {"outlier", p.outlier}, {"reordered", p.reordered()}, {"eq18_rotation_deg", p.eq18_rotation_deg},
                     {"eq18_translation_mm", p.eq18_translation_mm}, {"c1Mo", pose(p.c1Mo)}});
  }
  const StereoUncertainty& u = c.uncertainty;
  return {{"camera1", camera(c.camera1)},
          {"camera2", camera(c.camera2)},
          {"c2Mc1", pose(c.c2Mc1)},
          {"c2Mc1_eq18", pose(c.c2Mc1_initial)},
          {"baseline_mm", c.c2Mc1.t.norm() * 1e3},
          {"reprojection_rms_px", {c.rms1_px, c.rms2_px}},
          {"joint_rms_px", c.rms_px},
          {"initial_rms_px", c.initial_rms_px},
          {"uncertainty", {{"baseline_mm", u.baseline_mm}, {"rotation_deg", vec3(u.rotation_deg)}, {"translation_mm", vec3(u.translation_mm)},
                           {"camera1", intrinsicsSigma(u.camera1)}, {"camera2", intrinsicsSigma(u.camera2)}}},
          {"per_pair", pairs},
          {"pairs_used", c.pairs.size()},
          {"refused", pairNotes(c.refused)},
          {"iterations", c.iterations},
          {"converged", c.converged}};
}

nlohmann::json pairNotes(const std::vector<PairNote>& notes) {
  nlohmann::json out = nlohmann::json::array();
  for (const PairNote& n : notes) out.push_back({{"index", n.index}, {"label", n.label}, {"reason", n.reason}});
  return out;
}

nlohmann::json openCvStereo(const OpenCvStereoCalibration& c) {
  return {{"baseline_mm", c.c2Mc1.t.norm() * 1e3}, {"reprojection_rms_px", c.rms_px}, {"c2Mc1", pose(c.c2Mc1)},
          {"camera1", camera(c.camera1)}, {"camera2", camera(c.camera2)}};
}

namespace {
double medianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? NAN : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double worstOf(const std::vector<double>& v) { return v.empty() ? NAN : *std::max_element(v.begin(), v.end()); }
}  // namespace

nlohmann::json stereoCrossValidation(const std::vector<HeldOutPair>& folds) {
  nlohmann::json per_pair = nlohmann::json::array();
  std::vector<double> a, o;
  for (const HeldOutPair& h : folds) {
    per_pair.push_back({{"index", h.index}, {"label", h.label}, {"square_edge_rms_mm", h.asv.square_edge_rms_mm},
                        {"planarity_rms_mm", h.asv.planarity_rms_mm}, {"baseline_mm", h.asv_baseline_mm},
                        {"opencv_square_edge_rms_mm", h.opencv.square_edge_rms_mm}, {"opencv_baseline_mm", h.opencv_baseline_mm}});
    a.push_back(h.asv.square_edge_rms_mm);
    o.push_back(h.opencv.square_edge_rms_mm);
  }
  return {{"per_pair", per_pair}, {"median_square_edge_rms_mm", medianOf(a)}, {"worst_square_edge_rms_mm", worstOf(a)},
          {"opencv_median_square_edge_rms_mm", medianOf(o)}, {"opencv_worst_square_edge_rms_mm", worstOf(o)}};
}

nlohmann::json poseError(const PoseDistance& d) {
  return {{"rotation_deg", d.rotation_rad * kDegPerRad}, {"translation_mm", d.translation_m * 1e3}};
}

nlohmann::json armRecord(const PlantRecord& r) {
  nlohmann::json kinds = nlohmann::json::object();
  for (int k = 0; k < 4; ++k) kinds[toString(static_cast<LimitViolation::Kind>(k))] = r.counts[k];
  nlohmann::json first = nlohmann::json::array();
  for (std::size_t i = 0; i < r.violations.size() && i < 20; ++i) {
    const LimitViolation& v = r.violations[i];
    first.push_back({{"time_s", v.time_s}, {"joint", v.joint + 1}, {"kind", toString(v.kind)}, {"value", v.value}, {"limit", v.limit}});
  }
  return {{"limit_violations", r.total()},
          {"violations_by_kind", kinds},
          {"max_velocity_ratio", r.max_velocity_ratio},
          {"max_acceleration_ratio", r.max_acceleration_ratio},
          {"max_jerk_ratio", r.max_jerk_ratio},
          {"aborted", r.aborted},
          {"abort_reason", r.aborted ? nlohmann::json(r.abort_reason) : nlohmann::json(nullptr)},
          {"first_violations", first}};
}

nlohmann::json jointAxisFit(const JointAxisFit& fit) {
  const auto mm = [](const Eigen::Vector3d& v, double scale) { return nlohmann::json{v.x() * scale, v.y() * scale, v.z() * scale}; };
  return {{"axis_in_E", mm(fit.axis_in_E, 1.0)},
          {"point_in_E_mm", mm(fit.point_in_E, 1e3)},
          {"zero_offset_deg", fit.zero_offset_rad * kDegPerRad},
          {"gain", fit.gain},
          {"views", fit.views},
          {"residual", {{"angle_rms_deg", fit.angle_rms_rad * kDegPerRad}, {"axis_rms_deg", fit.axis_rms_rad * kDegPerRad},
                        {"translation_rms_mm", fit.translation_rms_m * 1e3}}}};
}

std::string dump(const nlohmann::json& j, int indent) {
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

nlohmann::json handEye(const HandEyeResult& r, HandEyeSetup setup, HandEyeMethod method, const ViewIndices& v) {
  const bool eth = setup == HandEyeSetup::EyeToHand;
  std::vector<int> indices = v.indices;  // none given: the views' positions
  for (std::size_t i = indices.size(); i < r.per_view.size(); ++i) indices.push_back(static_cast<int>(i));
  nlohmann::json views = nlohmann::json::array();
  for (std::size_t i = 0; i < r.per_view.size(); ++i) {
    views.push_back({{"index", indices[i]}, {"rotation_deg", r.per_view[i].rotation_deg}, {"translation_mm", r.per_view[i].translation_mm}});
  }
  nlohmann::json out;
  out = {{eth ? "rMc" : "eMc", pose(r.X)},
          {eth ? "eMo" : "rMo", pose(r.F)},
          {"method", toString(method)},
          {"residual", {{"rotation_deg", r.residual_rotation_deg}, {"translation_mm", r.residual_translation_mm}}},
          {"per_view", views},
          {"pairs_used", r.pairs_used},
          {"pairs_rejected", r.pairs_rejected},
          {"condition_rotation", r.condition_rotation},
          {"condition_translation", r.condition_translation},
          {"iterations", r.iterations},
          {"noise", {{"rotation_deg", r.rotation_noise_rad * kDegPerRad}, {"translation_mm", r.translation_noise_m * 1e3},
                     {"hand_rotation_deg", r.hand_rotation_noise_rad * kDegPerRad}}},
          {"indices", indices},
          {"skipped_indices", {{"no_camera_pose", v.no_camera_pose}, {"no_robot_pose", v.no_robot_pose}}}};
  if (method == HandEyeMethod::Refined) {
    nlohmann::json scores = nlohmann::json::array();
    for (const HandEyeModelScore& sc : r.model_scores) {
      nlohmann::json row{{"model", toString(sc.model)}, {"folds_failed", sc.folds_failed}};
      if (std::isfinite(sc.score)) {
        row["held_out"] = {{"rotation_deg", sc.rotation_deg}, {"translation_mm", sc.translation_mm}};
        row["score"] = sc.score;
      } else {
        row["score"] = nullptr;
      }
      scores.push_back(row);
    }
    out["noise_model"] = {{"used", toString(r.noise_model_used)}, {"reason", r.noise_model_reason}, {"scores", scores}};
  }
  if (r.uncertainty) {
    const HandEyeUncertainty& u = *r.uncertainty;
    const auto vec = [](const Eigen::Vector3d& x) { return std::vector<double>{x.x(), x.y(), x.z()}; };
    nlohmann::json correlation = nlohmann::json::array();
    for (int i = 0; i < 6; ++i) {
      std::vector<double> row(6);
      for (int j = 0; j < 6; ++j) row[static_cast<std::size_t>(j)] = u.correlation_XF(i, j);
      correlation.push_back(row);
    }
    out["uncertainty"] = {{eth ? "rMc" : "eMc", {{"rotation_deg", vec(u.X_rotation_deg)}, {"translation_mm", vec(u.X_translation_mm)}}},
                          {eth ? "eMo" : "rMo", {{"rotation_deg", vec(u.F_rotation_deg)}, {"translation_mm", vec(u.F_translation_mm)}}},
                          {"correlation", correlation},
                          {"warnings", u.warnings}};
  }
  return out;
}

nlohmann::json methodRun(const MethodRun& r, HandEyeSetup setup) {
  nlohmann::json row{{"method", r.name}, {"ok", r.ok}, {"time_us", r.time_us}};
  if (r.ok) {
    row[setup == HandEyeSetup::EyeToHand ? "rMc" : "eMc"] = pose(r.X);
    row["residual"] = {{"rotation_deg", r.residual_rotation_deg}, {"translation_mm", r.residual_translation_mm}};
    if (r.error_rotation_deg) row["error"] = {{"rotation_deg", *r.error_rotation_deg}, {"translation_mm", *r.error_translation_mm}};
  } else {
    row["note"] = r.note;
  }
  return row;
}

nlohmann::json crossValidation(const CrossValidation& cv, const std::vector<int>& indices) {
  const auto index = [&](std::size_t k) { return k < indices.size() ? indices[k] : static_cast<int>(k); };
  nlohmann::json rows = nlohmann::json::array();
  for (const CrossValidationRow& r : cv.rows) {
    nlohmann::json views = nlohmann::json::array();
    for (std::size_t k = 0; k < r.per_view.size(); ++k) {
      const HeldOutError& e = r.per_view[k];
      if (e.ok) {
        views.push_back({{"index", index(k)}, {"rotation_deg", e.rotation_deg}, {"translation_mm", e.translation_mm}});
      } else {
        views.push_back({{"index", index(k)}, {"failed", true}});
      }
    }
    nlohmann::json median = nullptr;
    if (std::isfinite(r.median_rotation_deg)) median = {{"rotation_deg", r.median_rotation_deg}, {"translation_mm", r.median_translation_mm}};
    rows.push_back({{"method", r.method},
                    {"fixed_pose", r.fixed_pose_estimated ? "estimated" : "averaged"},
                    {"median", median},
                    {"folds_failed", r.folds_failed},
                    {"note", r.note},
                    {"per_view", views}});
  }
  nlohmann::json outliers = nlohmann::json::array(), scores = nlohmann::json::array();
  for (std::size_t k : cv.outliers) outliers.push_back(index(k));
  for (std::size_t k = 0; k < cv.outlier_score.size(); ++k) scores.push_back({{"index", index(k)}, {"score", cv.outlier_score[k]}});
  return {{"folds", cv.outlier_score.size()}, {"outlier_ratio", cv.outlier_ratio}, {"asv_noise_model", cv.asv_noise_model}, {"outliers", outliers}, {"rows", rows}, {"outlier_score", scores}};
}

namespace {
nlohmann::json poseOrNull(const std::optional<Pose>& p) { return p ? pose(*p) : nlohmann::json(nullptr); }
nlohmann::json numberOrNull(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

}  // namespace

nlohmann::json trackedFrame(const TrackedFrame& f) {
  return {{"index", f.index},
          {"t_s", f.t_s},
          {"detected", f.detected},
          {"stereo", f.stereo},
          {"cMo", poseOrNull(f.cMo)},
          {"cMo_filtered", poseOrNull(f.cMo_filtered)},
          {"cMo_predicted", poseOrNull(f.cMo_predicted)},
          {"cMo_predicted_ahead", poseOrNull(f.cMo_predicted_ahead)},
          {"prediction_error_px", numberOrNull(f.prediction_error_px)},
          {"ahead_error_px", numberOrNull(f.ahead_error_px)},
          {"constant_position_error_px", numberOrNull(f.constant_position_error_px)},
          {"region", f.region ? nlohmann::json{f.region->x0, f.region->y0, f.region->x1, f.region->y1} : nlohmann::json(nullptr)},
          {"found_in_region", f.found_in_region},
          {"acceleration_probability", f.acceleration_probability}};
}

namespace {
nlohmann::json skippedList(const FrameSource& source) {
  nlohmann::json skipped = nlohmann::json::array();
  for (const SkippedFrame& k : source.skipped()) skipped.push_back({{"index", k.index}, {"reason", k.reason}});
  return skipped;
}
}  // namespace

nlohmann::json trackSummary(const TrackSummary& s, const FrameSource& source, int ahead) {
  return {{"source", source.name()},
          {"clock", toString(source.clock())},
          {"filter", toString(s.filter)},
          {"frames_read", s.frames},
          {"detected", s.detected},
          {"skipped", s.skipped},
          {"skipped_frames", skippedList(source)},
          {"scored", s.scored},
          {"prediction_median_px", s.prediction_median_px},
          {"prediction_rms_px", s.prediction_rms_px},
          {"ahead_frames", ahead},
          {"ahead_median_px", s.ahead_median_px},
          {"constant_position_median_px", s.constant_position_median_px},
          {"prediction_over_constant_position", s.ratio},
          {"region_searches", s.region_searches},
          {"found_in_region", s.found_in_region}};
}

nlohmann::json trackSummary(const TrackSummary& s, const StereoFrameSource& source, int ahead) {
  nlohmann::json j = trackSummary(s, source.source(1), ahead);
  j["source2"] = source.source(2).name();
  j["skipped2"] = skippedList(source.source(2));
  j["unpaired"] = {source.unpaired(1), source.unpaired(2)};
  return j;
}

nlohmann::json footageRun(const FootageRun& run, int ahead) {
  nlohmann::json frames = nlohmann::json::array();
  for (const TrackedFrame& f : run.frames) frames.push_back(trackedFrame(f));
  return {{"frames", frames}, {"summary", run.pairs ? trackSummary(run.summary, *run.pairs, ahead) : trackSummary(run.summary, *run.source, ahead)}};
}

}  // namespace asv::json
