// SPDX-License-Identifier: GPL-2.0-or-later
#include "paper/reference_setup.h"

#include <cmath>
#include <filesystem>

#include "camera/camera_io.h"
#include "geometry/error.h"
#include "io/indexed_files.h"
#include "io/yaml_fields.h"
#include "robot/robot_io.h"
#include "geometry/units.h"

namespace asv::paper {
namespace {

}  // namespace

std::vector<Eigen::Vector3d> ReferenceSetup::gridPoints() const {
  std::vector<Eigen::Vector3d> pts;
  const double x0 = -0.5 * (grid_cols - 1) * grid_pitch_m, y0 = -0.5 * (grid_rows - 1) * grid_pitch_m;
  for (int r = 0; r < grid_rows; ++r)
    for (int c = 0; c < grid_cols; ++c) pts.emplace_back(x0 + c * grid_pitch_m, y0 + r * grid_pitch_m, 0.0);
  return pts;
}

std::vector<Eigen::Vector3d> ReferenceSetup::hemispherePoints() const {
  std::vector<Eigen::Vector3d> pts;
  const int n_lat = static_cast<int>(std::floor(latitude_max_deg / latitude_step_deg + 1e-9)) + 1;
  const int n_lon = static_cast<int>(std::round(360.0 / longitude_step_deg));
  for (int i = 0; i < n_lat; ++i) {
    const double lat = i * latitude_step_deg * kRadPerDeg;
    for (int j = 0; j < n_lon; ++j) {
      const double lon = j * longitude_step_deg * kRadPerDeg;
      pts.emplace_back(hemisphere_radius_m * std::cos(lat) * std::cos(lon), hemisphere_radius_m * std::cos(lat) * std::sin(lon),
                       hemisphere_radius_m * std::sin(lat));
    }
  }
  pts.emplace_back(0.0, 0.0, hemisphere_radius_m);
  return pts;
}

ReferenceSetup loadReferenceSetup(const std::string& file) {
  const io::Field root = io::Field::load(file);
  ScrewChain robot = loadRobot(io::resolveRelative(file, root["robot"].text()));
  const auto joints = [&](const io::Field& f) {
    Eigen::VectorXd q = f.vector(robot.dof()) * kRadPerDeg;
    return q;
  };
  ReferenceSetup s{robot,
                   readCamera(io::resolveRelative(file, root["camera1"].text())),
                   readCamera(io::resolveRelative(file, root["camera2"].text())),
                   root["rMo"].pose(),
                   root["eMc1"].pose(),
                   root["eMc2"].pose(),
                   {},
                   joints(root["reconstruction_pose_deg"])};
  const io::Field stations = root["stations_deg"];
  for (std::size_t i = 0; i < stations.size(); ++i) s.stations.push_back(joints(stations[i]));
  const io::Field grid = root["grid"];
  s.grid_rows = static_cast<int>(grid["rows"].number(2, 1000));
  s.grid_cols = static_cast<int>(grid["cols"].number(2, 1000));
  s.grid_pitch_m = grid["pitch_m"].number(1e-6, 10);
  const io::Field hemi = root["hemisphere"];
  s.hemisphere_radius_m = hemi["radius_m"].number(1e-6, 100);
  s.latitude_max_deg = hemi["latitude_max_deg"].number(0, 89.999);
  s.latitude_step_deg = hemi["latitude_step_deg"].number(1e-3, 90);
  s.longitude_step_deg = hemi["longitude_step_deg"].number(1e-3, 360);
  return s;
}

ReconstructionReport reconstructHemisphere(const ReferenceSetup& truth, const StereoRig& rig_used, const Pose& eMc1_used,
                                           const StereoOptions& options) {
  const Pose rMe = truth.robot.forwardKinematics(truth.reconstruction_pose);
  const Pose c1Mo = (rMe * truth.eMc1).inverse() * truth.rMo;
  const Pose c2Mo = (rMe * truth.eMc2).inverse() * truth.rMo;
  const Pose rMc1_used = rMe * eMc1_used;
  ReconstructionReport report;
  for (const Eigen::Vector3d& P_w : truth.hemispherePoints()) {
    PointError pe;
    pe.P_w = P_w;
    pe.uv1 = truth.camera1.project(c1Mo.act(P_w));  // throws DegenerateError if not visible
    pe.uv2 = truth.camera2.project(c2Mo.act(P_w));
    pe.stereo = reconstruct(rig_used, pe.uv1, pe.uv2, options);
    pe.error_r = truth.rMo.act(P_w) - rMc1_used.act(pe.stereo.P_c1);
    if (pe.stereo.status != PointStatus::Ok) ++report.not_ok;
    report.max_error_m = std::max(report.max_error_m, pe.error_r.norm());
    report.max_abs_error_m = report.max_abs_error_m.cwiseMax(pe.error_r.cwiseAbs());
    report.points.push_back(pe);
  }
  return report;
}

}  // namespace asv::paper
