// SPDX-License-Identifier: GPL-2.0-or-later
#include "sim/comparison.h"

#include <Eigen/Dense>
#include <cmath>
#include <map>
#include <random>

#include "geometry/error.h"

namespace asv {

double depthCramerRao(const CameraModel& camera1, const CameraModel& camera2, const Pose& c2Mc1, const Pose& c1Mo, double tag_size_m,
                      bool stereo) {
  const double s = 0.5 * tag_size_m;
  const Eigen::Vector3d corners[4] = {{-s, -s, 0}, {s, -s, 0}, {s, s, 0}, {-s, s, 0}};
  // The pose is perturbed on the left in camera 1's frame, exp(delta) c1Mo, so that the translation
  // parameters are camera 1's axes and the z one is the depth asked for.
  const auto project = [&](const Eigen::Matrix<double, 6, 1>& d) {
    const Pose dM(Quaternion::fromRotationVector(d.tail<3>()), d.head<3>());
    const Pose M = dM * c1Mo;
    Eigen::VectorXd uv(stereo ? 16 : 8);
    for (Eigen::Index k = 0; k < 4; ++k) {
      uv.segment<2>(2 * k) = camera1.project(M.act(corners[k]));
      if (stereo) uv.segment<2>(8 + 2 * k) = camera2.project((c2Mc1 * M).act(corners[k]));
    }
    return uv;
  };
  Eigen::MatrixXd J(stereo ? 16 : 8, 6);
  const double h = 1e-7;
  for (int i = 0; i < 6; ++i) {
    Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
    d[i] = h;
    const Eigen::VectorXd a = project(d);
    d[i] = -h;
    J.col(i) = (a - project(d)) / (2 * h);
  }
  const Eigen::Matrix<double, 6, 6> F = J.transpose() * J;  // 1 px noise: the Fisher information
  const Eigen::Matrix<double, 6, 6> C = F.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
  if (!C.allFinite() || !(C(2, 2) > 0)) throw DegenerateError("depthCramerRao: the corners do not determine the pose");
  return std::sqrt(C(2, 2));
}

ComparisonResult compareControllers(const Scenario& base, const ComparisonOptions& o, const std::function<void(int, int)>& progress) {
  if (o.seeds < 1 || o.seeds > 1000) throw InputError("sim-compare: seeds must be 1..1000");
  if (!(o.start_spread_deg >= 0 && o.start_spread_deg <= 30)) throw InputError("sim-compare: start spread must be 0..30 deg");
  ComparisonResult out;
  out.crb_depth_mono_mm_per_px = 1e3 * depthCramerRao(base.camera1, base.camera2, base.eMc2_true.inverse() * base.eMc1_true, base.cdMo, base.tag_size_m, false);
  out.crb_depth_stereo_mm_per_px = 1e3 * depthCramerRao(base.camera1, base.camera2, base.eMc2_true.inverse() * base.eMc1_true, base.cdMo, base.tag_size_m, true);
  const bool joints = base.active != nullptr;
  const int total = 4 * o.seeds * (base.moving() ? 2 : 1) * (joints ? 2 : 1);
  int done = 0;
  for (int seed = 0; seed < o.seeds; ++seed) {
    std::mt19937_64 rng(1000 + static_cast<std::uint64_t>(seed));
    std::uniform_real_distribution<double> u(-o.start_spread_deg, o.start_spread_deg);
    Scenario start = base;
    for (Eigen::Index j = 0; j < start.q0.size(); ++j) start.q0[j] += u(rng) * M_PI / 180.0;
    if (!start.robot.positionLimitViolations(start.q0).empty()) start.q0 = base.q0;  // a start outside the limits: the scenario's own
    if (start.render.noise_sigma == 0) {
      start.render.noise_sigma = o.noise_sigma;
      if (start.detector_quad_sigma == 0) start.detector_quad_sigma = 0.8;  // AprilTag's advice for noisy images
    }
    start.render.seed = base.render.seed + 7919 * static_cast<std::uint64_t>(seed);
    for (ControllerKind controller : {ControllerKind::Pbvs, ControllerKind::Tracking}) {
      for (CameraMode cameras : {CameraMode::Stereo, CameraMode::Mono}) {
        for (bool gaze : {true, false}) {
          if (!gaze && !joints) continue;
          Scenario sc = start;
          sc.controller = controller;
          sc.cameras = cameras;
          if (joints) {
            auto a = std::make_shared<ActiveCameras>(*sc.active);
            a->gaze_enabled = gaze;
            sc.active = std::move(a);
          }
          ComparisonRun run;
          run.controller = controller;
          run.cameras = cameras;
          run.gaze = gaze;
          run.seed = seed;
          run.moving = runSimulation(sc);
          if (progress) progress(++done, total);
          if (!run.moving.log.empty()) {
            std::size_t both = 0;
            for (const StepLog& l : run.moving.log) both += l.cameras_used == 2 ? 1 : 0;
            run.both_cameras_fraction = static_cast<double>(both) / static_cast<double>(run.moving.log.size());
          }
          Scenario still = sc;
          if (base.moving()) {
            still.target_motion = TargetMotion();
            still.duration_s = 0;
            const SimulationResult r = runSimulation(still);
            if (progress) progress(++done, total);
            run.static_converged = r.converged;
            run.static_settling_s = r.converged ? r.sim_time_s : NAN;
            run.static_final_translation_mm = r.log.back().true_translation_mm;
            run.static_final_rotation_deg = r.log.back().true_rotation_deg;
          } else {
            run.static_converged = run.moving.converged;
            run.static_settling_s = run.moving.converged ? run.moving.sim_time_s : NAN;
            run.static_final_translation_mm = run.moving.log.back().true_translation_mm;
            run.static_final_rotation_deg = run.moving.log.back().true_rotation_deg;
          }
          run.moving.first1 = run.moving.first2 = run.moving.last1 = run.moving.last2 = vpImage<unsigned char>();  // no frames kept
          out.runs.push_back(std::move(run));
        }
      }
    }
  }
  return out;
}

namespace {
double meanOf(const std::vector<double>& v) {
  double s = 0;
  int n = 0;
  for (double x : v) {
    if (std::isfinite(x)) {
      s += x;
      ++n;
    }
  }
  return n ? s / n : NAN;
}
/// The largest (sign > 0) or smallest (sign < 0) finite value; NaN when there is none.
double extremeOf(const std::vector<double>& v, double sign) {
  double m = NAN;
  for (double x : v) {
    if (std::isfinite(x)) m = std::isnan(m) || sign * x > sign * m ? x : m;
  }
  return m;
}
struct Samples {
  std::vector<double> rms_t, max_t, rms_r, depth, lost, final_t, final_r, settle, both;
};
}  // namespace

std::string configurationLabel(const ComparisonRun& r, bool joints) {
  return std::string(toString(r.controller)) + " " + toString(r.cameras) + (joints ? (r.gaze ? " gaze" : " held") : "");
}

ComparisonSummary summarizeComparison(const ComparisonResult& result, bool joints) {
  std::vector<std::string> order;
  std::map<std::string, std::pair<ConfigurationSummary, Samples>> agg;
  for (const ComparisonRun& r : result.runs) {
    const std::string key = configurationLabel(r, joints);
    if (!agg.count(key)) order.push_back(key);
    auto& [c, x] = agg[key];
    const TrackingFigures& f = r.moving.tracking;
    ++c.runs;
    c.tracked += f.tracked;
    c.static_converged += r.static_converged;
    x.rms_t.push_back(f.rms_translation_mm);
    x.max_t.push_back(f.max_translation_mm);
    x.rms_r.push_back(f.rms_rotation_deg);
    x.depth.push_back(f.estimate_rms_depth_mm);
    x.lost.push_back(f.lost_steps);
    x.final_t.push_back(r.static_final_translation_mm);
    x.final_r.push_back(r.static_final_rotation_deg);
    x.settle.push_back(r.static_settling_s);
    x.both.push_back(r.both_cameras_fraction);
  }
  ComparisonSummary out;
  for (const std::string& key : order) {
    auto& [c, x] = agg[key];
    c.label = key;
    c.both_cameras_mean = meanOf(x.both), c.both_cameras_min = extremeOf(x.both, -1);
    c.rms_translation_mm = meanOf(x.rms_t), c.worst_rms_translation_mm = extremeOf(x.rms_t, 1);
    c.max_translation_mm = meanOf(x.max_t), c.worst_max_translation_mm = extremeOf(x.max_t, 1);
    c.rms_rotation_deg = meanOf(x.rms_r), c.worst_rms_rotation_deg = extremeOf(x.rms_r, 1);
    c.lost_steps = meanOf(x.lost), c.worst_lost_steps = extremeOf(x.lost, 1);
    c.estimate_rms_depth_mm = meanOf(x.depth);
    c.static_settling_s = meanOf(x.settle), c.worst_static_settling_s = extremeOf(x.settle, 1);
    c.static_final_translation_mm = meanOf(x.final_t), c.worst_static_final_translation_mm = extremeOf(x.final_t, 1);
    c.static_final_rotation_deg = meanOf(x.final_r), c.worst_static_final_rotation_deg = extremeOf(x.final_r, 1);
    out.configurations.push_back(c);
  }
  // The ratios: active cameras (gaze on) when there are joints.
  const std::string rig = joints ? " gaze" : "";
  const auto figure = [&](const std::string& key, double ConfigurationSummary::*field) {
    const auto it = agg.find(key);
    return it == agg.end() ? NAN : it->second.first.*field;
  };
  out.pbvs_over_tracking_rms = figure("pbvs stereo" + rig, &ConfigurationSummary::rms_translation_mm) /
                               figure("tracking stereo" + rig, &ConfigurationSummary::rms_translation_mm);
  out.depth_ratio_measured = figure("tracking stereo" + rig, &ConfigurationSummary::estimate_rms_depth_mm) /
                             figure("tracking mono" + rig, &ConfigurationSummary::estimate_rms_depth_mm);
  out.depth_ratio_bound = result.crb_depth_stereo_mm_per_px / result.crb_depth_mono_mm_per_px;
  return out;
}

}  // namespace asv
