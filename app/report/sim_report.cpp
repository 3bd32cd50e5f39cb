// SPDX-License-Identifier: GPL-2.0-or-later
#include "report/sim_report.h"

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <sstream>
#include <opencv2/imgproc.hpp>
#include <visp3/core/vpImageConvert.h>
#include <visp3/io/vpImageIo.h>

#include "common.h"
#include "geometry/units.h"
#include "report/plot.h"
#include "vision/detector.h"

namespace asv::app::report {
namespace {

/// A frame with its detections: each tag outlined in red with its id; the target (`target_px`: its
/// true centre's pixel, when it projects) outlined in green and labelled "target", the other tags
/// of its id being distractors.
void writeFrame(const std::string& file, const vpImage<unsigned char>& I, const TargetSpec& spec, int target_id,
                const std::optional<Eigen::Vector2d>& target_px) {
  cv::Mat gray, color;
  vpImageConvert::convert(I, gray);
  cv::cvtColor(gray, color, cv::COLOR_GRAY2BGR);
  AprilTagDetector detector(spec, true);
  for (const TagDetection& d : detector.detect(I)) {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    double side = 0;
    for (std::size_t k = 0; k < d.corners.size(); ++k) {
      centre += d.corners[k] / static_cast<double>(d.corners.size());
      side = std::max(side, (d.corners[k] - d.corners[(k + 1) % d.corners.size()]).norm());
    }
    const bool target = d.id == target_id && target_px && (centre - *target_px).norm() < 0.5 * side;
    const cv::Scalar outline = target ? cv::Scalar(0, 200, 0) : cv::Scalar(0, 0, 255);
    for (std::size_t k = 0; k < d.corners.size(); ++k) {
      const auto& a = d.corners[k];
      const auto& b = d.corners[(k + 1) % d.corners.size()];
      cv::line(color, cv::Point2d(a.x(), a.y()), cv::Point2d(b.x(), b.y()), outline, 2);
    }
    cv::putText(color, "id " + std::to_string(d.id) + (target ? " (target)" : ""), cv::Point2d(d.corners[0].x(), d.corners[0].y()),
                cv::FONT_HERSHEY_SIMPLEX, 1.0, cv::Scalar(0, 255, 0), 2);
  }
  vpImage<vpRGBa> out;
  vpImageConvert::convert(color, out);
  vpImageIo::write(out, file);
}

/// Where camera `c` (1 or 2) images the target's true centre in a step's frame (the hand as the
/// shutter opened, the target at mid-exposure); none when it does not project.
std::optional<Eigen::Vector2d> targetPixel(const Scenario& sc, const StepLog& log, int c) {
  Pose eMc = c == 1 ? sc.eMc1_true : sc.eMc2_true;
  if (sc.active) eMc = c == 1 ? sc.active->true1.eMc(log.theta1) : sc.active->true2.eMc(log.theta2);
  const Eigen::Vector3d P = (sc.robot.forwardKinematics(log.q) * eMc).inverse().act(sc.rMoAt(log.capture_s).t);
  Eigen::Vector2d uv;
  if (!(c == 1 ? sc.camera1 : sc.camera2).project(P, uv)) return std::nullopt;
  return uv;
}

std::map<std::string, int> stateCounts(const SimulationResult& r) {
  std::map<std::string, int> states;
  for (const StepLog& l : r.log) ++states[toString(l.state)];
  return states;
}

/// log.csv: one row a step; the joint columns follow the camera position, one per joint.
constexpr int kFirstVelocityColumn = 8, kFirstCameraColumn = 14, kFirstJointColumn = 17;

void writeLogs(const std::string& dir, const Scenario& sc, const SimulationResult& r) {
  std::ofstream c = openOut(dir + "/log.csv");
  c << std::setprecision(10) << "time_s,state,tags_seen,est_t_mm,est_r_deg,true_t_mm,true_r_deg,vx,vy,vz,wx,wy,wz,cam_x_m,cam_y_m,cam_z_m";
  for (std::size_t j = 0; j < sc.robot.dof(); ++j) c << ",q" << j + 1 << "_deg";
  c << ",capture_s,available_s,command_s,render_ms,target_x_m,target_y_m,target_z_m,target_est_x_m,target_est_y_m,target_est_z_m,"
       "target_vx_m_s,target_vy_m_s,target_vz_m_s,target_est_vx_m_s,target_est_vy_m_s,target_est_vz_m_s,pose_err_x_mm,pose_err_y_mm,pose_err_z_mm,"
       "cameras_used";
  // Active cameras: the TRUE camera joints, after every other column.
  const std::size_t dof1 = sc.active ? sc.active->true1.dof() : 0, dof2 = sc.active ? sc.active->true2.dof() : 0;
  for (std::size_t j = 0; j < dof1; ++j) c << ",camera1_joint" << j + 1 << "_deg";
  for (std::size_t j = 0; j < dof2; ++j) c << ",camera2_joint" << j + 1 << "_deg";
  // The wall time of each part of the step, last (summary.json's step_time_ms are their medians).
  c << ",step_ms,capture_ms,detect_ms,reacquire_ms,estimate_ms,control_ms\n";
  for (const StepLog& l : r.log) {
    c << l.time_s << "," << toString(l.state) << "," << l.tags_seen << "," << l.estimated_translation_mm << "," << l.estimated_rotation_deg << ","
      << l.true_translation_mm << "," << l.true_rotation_deg;
    for (int k = 0; k < 6; ++k) c << "," << l.v_c[k];
    c << "," << l.camera_position_m.x() << "," << l.camera_position_m.y() << "," << l.camera_position_m.z();
    for (Eigen::Index j = 0; j < l.q.size(); ++j) c << "," << l.q[j] * kDegPerRad;
    c << "," << l.capture_s << "," << l.available_s << "," << l.command_s << "," << l.render_wall_s * 1e3;
    for (const Eigen::Vector3d* v : {&l.target_true_m, &l.target_estimated_m, &l.target_velocity_true_m_s, &l.target_velocity_estimated_m_s,
                                     &l.estimate_error_c1_mm}) {
      for (int k = 0; k < 3; ++k) c << "," << (*v)[k];
    }
    c << "," << l.cameras_used;
    for (const Eigen::VectorXd* th : {&l.theta1, &l.theta2}) {
      for (Eigen::Index j = 0; j < th->size(); ++j) c << "," << (*th)[j] * kDegPerRad;
    }
    for (double s : {l.step_wall_s, l.capture_wall_s, l.detect_wall_s, l.reacquire_wall_s, l.estimate_wall_s, l.control_wall_s}) c << "," << s * 1e3;
    c << "\n";
  }
  if (!sc.robot.ideal()) {
    // The plant: each joint's commanded acceleration and jerk against its limits, per frame period.
    std::ofstream a = openOut(dir + "/arm.csv");
    a << std::setprecision(6) << "time_s";
    for (const char* kind : {"acceleration", "jerk"}) {
      for (std::size_t j = 0; j < sc.robot.dof(); ++j) a << ",j" << j + 1 << "_" << kind << "_ratio";
    }
    a << "\n";
    for (const StepLog& l : r.log) {
      a << l.time_s;
      for (const Eigen::VectorXd* v : {&l.acceleration_ratio, &l.jerk_ratio}) {
        for (std::size_t j = 0; j < sc.robot.dof(); ++j) a << "," << (static_cast<Eigen::Index>(j) < v->size() ? (*v)[static_cast<Eigen::Index>(j)] : 0.0);
      }
      a << "\n";
    }
  }
  std::ofstream lim = openOut(dir + "/limits.csv");
  lim << std::setprecision(10) << "joint,min_deg,max_deg\n";
  for (std::size_t j = 0; j < sc.robot.dof(); ++j) {
    lim << j + 1 << "," << sc.robot.joints()[j].limits.position_min * kDegPerRad << "," << sc.robot.joints()[j].limits.position_max * kDegPerRad
        << "\n";
  }
}

std::string trackingMarkdown(const Scenario& sc, const SimulationResult& r) {
  std::ostringstream md;
  md << std::setprecision(4);
  const LoopTiming& t = r.timing;
  md << "Controller `" << toString(r.controller) << "`, cameras `" << toString(r.cameras) << "`. ";
  if (t.synchronous()) {
    md << "Clock: frame-synchronous (one command per frame, at the frame; no delays modelled).\n\n";
  } else {
    double render_ms = 0;
    for (const StepLog& l : r.log) render_ms = std::max(render_ms, l.render_wall_s * 1e3);
    md << "Clock: camera " << 1.0 / sc.dt_s << " Hz, commands " << t.control_rate_hz << " Hz. Every frame carried the same modelled delays: "
       << "exposure " << t.exposure_s * 1e3 << " ms (the pose refers to its middle" << (sc.motion_blur ? "; the image is motion-blurred over it" : "")
       << "), then " << t.processing_s * 1e3 << " ms until the pose reaches the controller (render + detect + estimate; measured wall time of the "
       << "render here: at most " << render_ms << " ms), then the first command using it after at most one control period, acting "
       << t.command_delay_s * 1e3 << " ms later: " << (t.exposure_s / 2 + t.processing_s + t.command_delay_s) * 1e3 << " to "
       << (t.exposure_s / 2 + t.processing_s + t.command_delay_s + 1.0 / t.control_rate_hz) * 1e3
       << " ms from the pose's instant to the arm. Per-frame times: `capture_s`, `available_s`, `command_s` in log.csv.\n\n";
  }
  if (!r.moving) return md.str();
  const TrackingFigures& f = r.tracking;
  md << "Moving target (" << toString(sc.target_motion.type) << ", " << f.target_speed_m_s << " m/s). TRUE tracking error of camera 1 from "
     << f.from_s << " s to " << f.to_s << " s (" << f.frames << " frames):\n\n| figure | value |\n|---|---|\n"
     << "| tracked | " << (f.tracked ? "yes" : "no") << " (" << 100.0 * f.tracked_fraction << " % of the window's frames inside the tolerance) |\n| RMS | " << f.rms_translation_mm << " mm, " << f.rms_rotation_deg << " deg |\n"
     << "| max | " << f.max_translation_mm << " mm, " << f.max_rotation_deg << " deg |\n| frames lost / unseen | " << f.lost_steps << " / "
     << f.unseen_steps << " |\n| pose estimate RMS, depth / lateral | " << f.estimate_rms_depth_mm << " / " << f.estimate_rms_lateral_mm
     << " mm |\n| target velocity estimate RMS error | " << f.velocity_rms_error_m_s * 1e3 << " mm/s |\n";
  if (std::isfinite(f.reacquired_after_frames)) {
    md << "| occlusion: re-acquired after | " << f.reacquired_after_frames << " frames |\n| occlusion: back within " << sc.tracking_tolerance_mm
       << " mm / " << sc.tracking_tolerance_deg << " deg after | " << f.back_in_tolerance_after_s << " s |\n";
  }
  md << "\n";
  return md.str();
}

}  // namespace

nlohmann::json trackingJson(const TrackingFigures& f) {
  const auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"from_s", f.from_s},
          {"to_s", f.to_s},
          {"frames", f.frames},
          {"rms_translation_mm", num(f.rms_translation_mm)},
          {"max_translation_mm", num(f.max_translation_mm)},
          {"rms_rotation_deg", num(f.rms_rotation_deg)},
          {"max_rotation_deg", num(f.max_rotation_deg)},
          {"lost_steps", f.lost_steps},
          {"unseen_steps", f.unseen_steps},
          {"target_speed_m_s", f.target_speed_m_s},
          {"estimate_rms_depth_mm", num(f.estimate_rms_depth_mm)},
          {"estimate_rms_lateral_mm", num(f.estimate_rms_lateral_mm)},
          {"estimate_frames", f.estimate_frames},
          {"velocity_rms_error_m_s", num(f.velocity_rms_error_m_s)},
          {"reacquired_after_frames", num(f.reacquired_after_frames)},
          {"back_in_tolerance_after_s", num(f.back_in_tolerance_after_s)},
          {"tracked", f.tracked},
          {"tracked_fraction", f.tracked_fraction}};
}

namespace {
double medianOf(std::vector<double> v) {
  if (v.empty()) return NAN;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  return v[m];
}

/// Each part's median over the steps, or with `mean` its mean (what steps_per_second counts).
nlohmann::json stepTimeJson(const SimulationResult& r, bool mean = false) {
  const auto part = [&](double StepLog::*field) {
    std::vector<double> v;
    for (const StepLog& l : r.log) v.push_back(l.*field * 1e3);
    double m = NAN;
    if (!mean) m = medianOf(v);
    else if (!v.empty()) m = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
    return std::isfinite(m) ? nlohmann::json(m) : nlohmann::json(nullptr);
  };
  return {{"render_ms", part(&StepLog::render_wall_s)},     {"detect_ms", part(&StepLog::detect_wall_s)},
          {"capture_ms", part(&StepLog::capture_wall_s)},   {"reacquire_ms", part(&StepLog::reacquire_wall_s)},
          {"estimate_ms", part(&StepLog::estimate_wall_s)}, {"control_ms", part(&StepLog::control_wall_s)},
          {"observer_ms", part(&StepLog::observer_wall_s)}, {"step_ms", part(&StepLog::step_wall_s)}};
}

nlohmann::json sceneJson(const Scenario& sc, const SimulationResult& r) {
  int foreign = 0, wrong_size = 0, frames_with = 0, ambiguous = 0;
  for (const StepLog& l : r.log) {
    foreign += l.foreign_detections;
    wrong_size += l.wrong_size;
    frames_with += l.foreign_detections > 0;
    ambiguous += l.ambiguous;
  }
  return {{"realistic", sc.realistic},
          {"photos", sc.realistic ? sc.scene_options.photos.size() : 0},
          {"distractors", sc.realistic ? sc.scene_options.distractors.size() : 0},
          {"foreign_detections_ignored", foreign},
          {"wrong_size_detections_ignored", wrong_size},
          {"frames_with_foreign_detections", frames_with},
          {"ambiguous_frames", ambiguous},
          {"sparse_regions", r.sparse_regions},
          {"sparse_redrawn", r.sparse_redrawn},
          {"survey_period", sc.survey_period}};
}
}  // namespace

/// How often both cameras gave the pose (stereo), and the active cameras' joints.
nlohmann::json viewJson(const Scenario& sc, const SimulationResult& r) {
  int both = 0, either = 0, first = -1, after = 0;
  for (std::size_t k = 0; k < r.log.size(); ++k) {
    const StepLog& l = r.log[k];
    both += l.cameras_used == 2;
    either += l.cameras_used > 0;
    if (first < 0 && l.cameras_used == 2) first = static_cast<int>(k);
    after += first >= 0 && l.cameras_used == 2;
  }
  const double n = std::max<double>(1.0, static_cast<double>(r.log.size()));
  // From the first stereo frame on: what the gaze keeps once it has acquired the tag in both views.
  const double n_after = first < 0 ? 0.0 : static_cast<double>(r.log.size()) - first;
  nlohmann::json j = {{"stereo_steps", both},
                      {"stereo_fraction", both / n},
                      {"first_stereo_step", first},
                      {"stereo_fraction_after_first", first < 0 ? nlohmann::json(nullptr) : nlohmann::json(after / n_after)},
                      {"steps_with_a_pose", either},
                      {"active_cameras", sc.active != nullptr}};
  if (sc.active) {
    for (int c = 1; c <= 2; ++c) {
      const CameraMount& m = sc.active->truth(c);
      nlohmann::json joints = nlohmann::json::array();
      for (std::size_t k = 0; k < m.dof(); ++k) {
        double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
        for (const StepLog& l : r.log) {
          const Eigen::VectorXd& th = c == 1 ? l.theta1 : l.theta2;
          lo = std::min(lo, th[static_cast<Eigen::Index>(k)] * kDegPerRad);
          hi = std::max(hi, th[static_cast<Eigen::Index>(k)] * kDegPerRad);
        }
        const Eigen::VectorXd& last = c == 1 ? r.log.back().theta1 : r.log.back().theta2;
        joints.push_back({{"min_deg", lo}, {"max_deg", hi}, {"final_deg", last[static_cast<Eigen::Index>(k)] * kDegPerRad}});
      }
      j["camera" + std::to_string(c) + "_joints"] = joints;
    }
    j["gaze"] = sc.active->gaze_enabled;
  }
  return j;
}

nlohmann::json simSummary(const Scenario& sc, const SimulationResult& r) {
  const StepLog& last = r.log.back();
  const auto err = [](double t_mm, double r_deg) {
    const auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
    return nlohmann::json{{"translation_mm", num(t_mm)}, {"rotation_deg", num(r_deg)}};
  };
  nlohmann::json j = {{"scenario", sc.name},
          {"converged", r.converged},
          {"iterations", r.iterations},
          {"sim_time_s", r.sim_time_s},
          {"final_estimated_error", err(last.estimated_translation_mm, last.estimated_rotation_deg)},
          {"final_true_error", err(last.true_translation_mm, last.true_rotation_deg)},
          {"max_joint_velocity_deg_s", r.max_joint_velocity_deg_s},
          {"steps_per_second", r.iterations / std::max(r.wall_time_s, 1e-9)},
          {"setup_wall_s", r.setup_wall_s},
          {"step_time_ms", stepTimeJson(r)},
          {"step_time_mean_ms", stepTimeJson(r, true)},
          {"scene", sceneJson(sc, r)},
          {"views", viewJson(sc, r)},
          {"states", stateCounts(r)},
          {"calibration", sc.calibration_note},
          {"controller", toString(r.controller)},
          {"cameras", toString(r.cameras)},
          {"timing", {{"control_rate_hz", r.timing.control_rate_hz > 0 ? r.timing.control_rate_hz : 1.0 / sc.dt_s},
                      {"camera_rate_hz", 1.0 / sc.dt_s},
                      {"exposure_ms", r.timing.exposure_s * 1e3},
                      {"processing_ms", r.timing.processing_s * 1e3},
                      {"command_delay_ms", r.timing.command_delay_s * 1e3},
                      {"motion_blur", sc.motion_blur}}},
          {"succeeded", r.succeeded()}};
  if (r.moving) j["tracking"] = trackingJson(r.tracking);
  j["arm"] = json::armRecord(r.arm);
  j["arm"]["ideal"] = sc.robot.ideal();
  j["arm"]["command_shaping"] = sc.command_shaping && !sc.robot.ideal();
  return j;
}

namespace {
/// The parts of a step's median time, in ms to 3 significant digits: the step, then its parts.
std::string stepTimes(const nlohmann::json& ms) {
  std::ostringstream o;
  o << std::setprecision(3) << ms["step_ms"].get<double>() << " ms: capture " << ms["capture_ms"].get<double>() << " (render "
    << ms["render_ms"].get<double>() << ", detect " << ms["detect_ms"].get<double>() << "), estimate " << ms["estimate_ms"].get<double>()
    << ", control " << ms["control_ms"].get<double>();
  return o.str();
}

/// "SERVOING 54, ONE_CAMERA 43, ...", the most frequent first.
std::string stateList(const nlohmann::json& counts) {
  std::vector<std::pair<int, std::string>> v;
  for (auto it = counts.begin(); it != counts.end(); ++it) v.emplace_back(it.value().get<int>(), it.key());
  std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first != b.first ? a.first > b.first : a.second < b.second; });
  std::string out;
  for (const auto& [n, name] : v) out += (out.empty() ? "" : ", ") + name + " " + std::to_string(n);
  return out;
}

constexpr const char* kStateLegend =
    "States: SERVOING, both cameras see the target (stereo pose); ONE_CAMERA, one does (monocular pose); PREDICTING, neither does "
    "and the tracking controller follows its prediction; TARGET_LOST, no pose and no prediction to follow (the arm stops); "
    "RECOVERED, the first step after a loss; STALE_POSE, the newest pose is too old to act on (zero command; docs/messages.md).";

/// The first and last frames of both cameras, with their detections and the target marked.
void writeFrames(const std::string& dir, const Scenario& sc, const SimulationResult& r) {
  if (r.log.empty()) return;
  const TargetSpec spec = sc.scene().tagSpec();
  writeFrame(dir + "/frame_first_camera1.png", r.first1, spec, sc.tag_id, targetPixel(sc, r.log.front(), 1));
  writeFrame(dir + "/frame_first_camera2.png", r.first2, spec, sc.tag_id, targetPixel(sc, r.log.front(), 2));
  writeFrame(dir + "/frame_last_camera1.png", r.last1, spec, sc.tag_id, targetPixel(sc, r.log.back(), 1));
  writeFrame(dir + "/frame_last_camera2.png", r.last2, spec, sc.tag_id, targetPixel(sc, r.log.back(), 2));
}

/// gnuplot's loop over `count` columns from `first`: "[k=first:last]".
std::string columnRange(int first, int count) { return "[k=" + std::to_string(first) + ":" + std::to_string(first + count - 1) + "]"; }

/// The plant's plots: each joint's commanded acceleration and jerk over their limits (1 = the limit).
std::string armPlots(Plotter& plots, const Scenario& sc, const std::string& csv) {
  const int n = static_cast<int>(sc.robot.dof());
  const std::string common = "set xlabel 'time (s)'\nset ylabel '|commanded| / limit'\nset key outside\nset datafile separator ','\n";
  return plots.plot("arm_acceleration", "set title 'Joint acceleration against its limit (peak per frame period)'\n" + common + "plot for " +
                                            columnRange(2, n) + " '" + csv + "' using 1:k with lines lw 2 title sprintf('j%d', k - 1), 1 with lines dt 2 lc 'black' title 'limit'\n") +
         "\n\n" +
         plots.plot("arm_jerk", "set title 'Joint jerk against its limit (peak per frame period)'\n" + common + "plot for " + columnRange(2 + n, n) + " '" + csv +
                                    "' using 1:k with lines lw 2 title sprintf('j%d', k - 1 - " + std::to_string(n) + "), 1 with lines dt 2 lc 'black' title 'limit'\n");
}

/// The arm's lines of the report: the ideal arm, or the plant's violations, peaks and policy.
std::string armMarkdown(const Scenario& sc, const SimulationResult& r) {
  std::ostringstream md;
  md << std::setprecision(3);
  if (sc.robot.ideal()) {
    md << "The arm: ideal (its robot file gives no acceleration or jerk limit, velocity loop or latency: a command is the joints' velocity at once).\n\n";
    return md.str();
  }
  const PlantRecord& a = r.arm;
  md << "The arm: " << sc.robot.name() << " as a plant at 1 kHz, command shaping " << (sc.command_shaping ? "on" : "off") << ", limits "
     << (sc.robot.plant().limits == LimitPolicy::Abort ? "abort" : "clamp") << ". Limit violations: " << a.total() << " (velocity "
     << a.count(LimitViolation::Kind::Velocity) << ", acceleration " << a.count(LimitViolation::Kind::Acceleration) << ", jerk "
     << a.count(LimitViolation::Kind::Jerk) << ", position " << a.count(LimitViolation::Kind::Position) << "); peak commanded acceleration "
     << a.max_acceleration_ratio << " of its limit, jerk " << a.max_jerk_ratio << ".";
  if (a.aborted) md << " **" << a.abort_reason << ".**";
  md << "\n\n";
  return md.str();
}

/// A moving target's plots: the TRUE tracking error, the target's path, its velocity's and the pose
/// estimate's errors.
std::string trackingPlots(Plotter& plots, const Scenario& sc, const SimulationResult& r, const std::string& log) {
  const int q_end = kFirstJointColumn + static_cast<int>(sc.robot.dof());  // first column after the joints
  const auto col = [&](int k) { return std::to_string(q_end + k); };
  std::ostringstream from_text;
  from_text << r.tracking.from_s;
  const std::string from = from_text.str();
  return plots.plot("tracking_error", "set title 'Tracking: TRUE error of camera 1 against the desired pose (window from " + from + " s)'\n"
                                         "set xlabel 'time (s)'\nset ylabel 'translation (mm)'\nset y2label 'rotation (deg)'\nset y2tics\n"
                                         "set logscale y\nset logscale y2\nset arrow from " + from + ", graph 0 to " + from + ", graph 1 nohead dt 3\n"
                                         "plot '" + log + "' using 1:6 with lines lw 2 title 'true |t|', '' using 1:7 axes x1y2 with lines lw 2 title 'true theta'\n") +
            "\n\n" +
            plots.plot("target_path", "set title 'The target in {R}: true and estimated centre'\nset xlabel 'x (m)'\nset ylabel 'y (m)'\nset size ratio -1\n"
                                      "plot '" + log + "' using " + col(4) + ":" + col(5) + " with lines lw 3 title 'true', '' using " + col(7) + ":" + col(8) +
                                      " with points pt 7 ps 0.4 title 'estimated (controller)'\n") +
            "\n\n" +
            plots.plot("target_velocity_error", "set title 'Estimated target velocity minus the truth'\nset xlabel 'time (s)'\nset ylabel 'mm/s'\n"
                                                "plot '" + log + "' using 1:(1e3*($" + col(13) + "-$" + col(10) + ")) with lines lw 2 title 'vx', '' using 1:(1e3*($" +
                                                col(14) + "-$" + col(11) + ")) with lines lw 2 title 'vy', '' using 1:(1e3*($" + col(15) + "-$" + col(12) +
                                                ")) with lines lw 2 title 'vz'\n") +
            "\n\n" +
            plots.plot("pose_estimate_error", "set title 'Pose estimate c1Mo minus the truth, camera 1 axes'\nset xlabel 'time (s)'\nset ylabel 'mm'\n"
                                              "plot '" + log + "' using 1:" + col(16) + " with lines title 'x', '' using 1:" + col(17) +
                                              " with lines title 'y', '' using 1:" + col(18) + " with lines lw 2 title 'z (optical axis)'\n");
}
}  // namespace

void writeSimReport(const std::string& dir, const std::string& config, const Scenario& sc, const SimulationResult& r) {
  std::filesystem::create_directories(dir);
  const nlohmann::json summary = simSummary(sc, r);
  openOut(dir + "/summary.json") << json::dump(summary, 2) << "\n";
  writeLogs(dir, sc, r);
  writeFrames(dir, sc, r);
  Plotter plots(dir);
  const std::string log = dir + "/log.csv";
  const std::string p_err = plots.plot("error", "set title 'Servo error (" + std::string(sc.controller == ControllerKind::Pbvs ? "PBVS" : "tracking") + " controller)'\nset xlabel 'time (s)'\nset ylabel 'translation (mm)'\nset y2label 'rotation (deg)'\n"
                                                "set y2tics\nset logscale y\nset logscale y2\n"
                                                "plot '" + log + "' using 1:4 with lines lw 2 title 'estimated |t|', '' using 1:6 with lines dt 2 lw 2 title 'true |t|', "
                                                "'' using 1:5 axes x1y2 with lines lw 2 title 'estimated theta', '' using 1:7 axes x1y2 with lines dt 2 lw 2 title 'true theta'\n");
  const std::string p_vel = plots.plot("velocity", "set title 'Camera velocity (camera 1 frame)'\nset xlabel 'time (s)'\nset ylabel 'm/s, rad/s'\n"
                                                   "plot for " + columnRange(kFirstVelocityColumn, 6) + " '" + log + "' using 1:k with lines lw 2\n");
  const std::string p_q = plots.plot("joints", "set title 'Joint positions (limits: see limits.csv)'\nset xlabel 'time (s)'\nset ylabel 'deg'\n"
                                               "plot for " + columnRange(kFirstJointColumn, static_cast<int>(sc.robot.dof())) + " '" + log +
                                               "' using 1:k with lines lw 2\n");
  const std::string p_path = plots.plot("path", "set title 'Camera 1 path in {R} (PBVS on a still target: a straight line expected)'\nset xlabel 'x (m)'\nset ylabel 'y (m)'\n"
                                                "set zlabel 'z (m)'\nset view 60,30\nsplot '" + log + "' using " + std::to_string(kFirstCameraColumn) + ":" +
                                                std::to_string(kFirstCameraColumn + 1) + ":" + std::to_string(kFirstCameraColumn + 2) +
                                                " with linespoints pt 7 ps 0.4 title 'camera 1'\n");
  const std::string p_track = r.moving ? trackingPlots(plots, sc, r, log) : std::string();
  const std::string p_arm = sc.robot.ideal() ? std::string() : armPlots(plots, sc, dir + "/arm.csv");
  const StepLog& last = r.log.back();
  std::ofstream md = openOut(dir + "/report.md");
  md << std::setprecision(4) << "# asv sim: " << sc.name << "\n\nScenario: `" << config << "`. The renderer uses the TRUE rig, "
     << "the controller the calibrated one (" << sc.calibration_note << "); camera " << 1.0 / sc.dt_s << " Hz" << (r.timing.synchronous() ? ", control at camera rate" : "") << ".\n\n"
     << "| figure | value |\n|---|---|\n| " << (r.moving ? "tracked (TRUE error inside the tolerance for 95 % of the window)" : "converged") << " | "
     << ((r.moving ? r.tracking.tracked : r.converged) ? "yes" : "no") << " |\n| iterations | " << r.iterations
     << " |\n| simulated time | " << r.sim_time_s << " s |\n| final estimated error | " << last.estimated_translation_mm << " mm, "
     << last.estimated_rotation_deg << " deg (thresholds " << sc.converged_translation_mm << " mm, " << sc.converged_rotation_deg << " deg) |\n"
     << "| final TRUE error | " << last.true_translation_mm << " mm, " << last.true_rotation_deg << " deg |\n"
     << "| max joint velocity | " << r.max_joint_velocity_deg_s << " deg/s |\n| steps per second | " << summary["steps_per_second"].get<double>()
     << " |\n| median time per step | " << stepTimes(summary["step_time_ms"]) << " |\n| scene | "
     << (sc.realistic ? std::to_string(sc.scene_options.photos.size()) + " background photographs, " + std::to_string(sc.scene_options.distractors.size()) + " distractor tags"
                      : std::string("the tag alone on a uniform field"))
     << " |\n| foreign detections seen and ignored | " << summary["scene"]["foreign_detections_ignored"].get<int>() << " (of which "
     << summary["scene"]["wrong_size_detections_ignored"].get<int>() << " of the target's id and the wrong size; in "
     << summary["scene"]["frames_with_foreign_detections"].get<int>() << " frames; " << summary["scene"]["ambiguous_frames"].get<int>()
     << " frames ambiguous) |\n| states (steps) | " << stateList(summary["states"]) << " |\n"
     << "| steps with the stereo pose (both cameras) | " << summary["views"]["stereo_steps"].get<int>() << " of " << r.log.size() << " |\n"
     << (sc.active ? "| servoed frame | the hand (active cameras, gaze " + std::string(sc.active->gaze_enabled ? "on" : "off") + "): " +
                         json::dump(summary["views"]) + " |\n"
                   : std::string("| servoed frame | camera 1 (fixed rig) |\n"))
     << "\n" << kStateLegend << "\n\n"
     << armMarkdown(sc, r) << trackingMarkdown(sc, r) << p_track << (p_track.empty() ? "" : "\n\n") << p_arm << (p_arm.empty() ? "" : "\n\n") << p_err << "\n\n" << p_vel << "\n\n" << p_q << "\n\n" << p_path << "\n\n"
     << "First frames (detections in red):\n\n![c1](frame_first_camera1.png) ![c2](frame_first_camera2.png)\n\n"
     << "Last frames:\n\n![c1](frame_last_camera1.png) ![c2](frame_last_camera2.png)\n\nData: `log.csv`, `summary.json`, `limits.csv`.\n"
     << plots.failuresMarkdown();
}

}  // namespace asv::app::report
