// SPDX-License-Identifier: GPL-2.0-or-later
#include "json/json.h"

#include "geometry/units.h"

namespace asv::json {

nlohmann::json pose(const Pose& p) {
  const Quaternion q = p.q.canonical();
  const Eigen::Vector3d tu = q.toRotationVector();
  return {{"translation_m", {p.t.x(), p.t.y(), p.t.z()}},
          {"quaternion_wxyz", {q.w, q.x, q.y, q.z}},
          {"theta_u_rad", {tu.x(), tu.y(), tu.z()}}};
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

}  // namespace asv::json
