// SPDX-License-Identifier: GPL-2.0-or-later
// asv's results as JSON, the one layout every edge prints (the CLI's --json, the Python module's
// to_dict): a pose is {"translation_m", "quaternion_wxyz" (w >= 0), "theta_u_rad"}, figures carry
// their unit in the key.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "calibration/compare.h"
#include "calibration/cross_validation.h"
#include "calibration/hand_eye.h"
#include "calibration/joint_axis.h"
#include "calibration/stereo_calibration.h"
#include "camera/camera_model.h"
#include "geometry/pose.h"
#include "robot/arm_plant.h"
#include "servo/footage_tracker.h"

namespace asv::json {

/// {"translation_m": [...], "quaternion_wxyz": [...], "theta_u_rad": [...]}, the quaternion with w >= 0.
nlohmann::json pose(const Pose& p);

/// A pose error: {"rotation_deg", "translation_mm"}.
nlohmann::json poseError(const PoseDistance& d);

/// A camera joint's fit: {"axis_in_E", "point_in_E_mm", "zero_offset_deg", "gain", "views",
/// "residual": {"angle_rms_deg", "axis_rms_deg", "translation_rms_mm"}}.
nlohmann::json jointAxisFit(const JointAxisFit& fit);

/// The arm's record (robot/arm_plant.h): {limit_violations, violations_by_kind {velocity,
/// acceleration, jerk, position}, max_velocity_ratio, max_acceleration_ratio, max_jerk_ratio (peak
/// over the joints of |commanded| / limit; 0 where a joint has no such limit), aborted,
/// abort_reason (null unless aborted), first_violations [up to 20 {time_s, joint, kind, value, limit}]}.
nlohmann::json armRecord(const PlantRecord& r);

/// {"fx", "fy", "u0", "v0" (px), "width", "height", "distortion": {"model", "coefficients"
/// (OpenCV's order) | "k_px2"}}.
nlohmann::json camera(const CameraModel& c);

/// The object `asv stereo-calibrate --json` is built on: camera1, camera2, c2Mc1, baseline_mm,
/// reprojection_rms_px [cam1, cam2], joint_rms_px, initial_rms_px, uncertainty, per_pair, pairs_used, refused,
/// iterations.
nlohmann::json stereoCalibration(const StereoCalibration& c);

/// [{"index", "label", "reason"}, ...]: pairs skipped or refused.
nlohmann::json pairNotes(const std::vector<PairNote>& notes);

/// {"baseline_mm", "reprojection_rms_px", "c2Mc1", "camera1", "camera2"} of cv::stereoCalibrate.
nlohmann::json openCvStereo(const OpenCvStereoCalibration& c);

/// {"per_pair": [...], "median_square_edge_rms_mm", "worst_square_edge_rms_mm" and OpenCV's two}
/// (the median of an even count is the mean of the middle two).
nlohmann::json stereoCrossValidation(const std::vector<HeldOutPair>& folds);

/// `j` as text; never throws on strings that are not UTF-8 (they get U+FFFD).
/// One frame of `asv track`: {"index", "t_s", "detected", "cMo", "cMo_filtered", "cMo_predicted",
/// "cMo_predicted_ahead" (poses or null), "prediction_error_px", "ahead_error_px",
/// "constant_position_error_px" (px or null)}.
nlohmann::json trackedFrame(const TrackedFrame& f);
/// The summary of `asv track` over a source: its name and clock, frames read / detected / skipped
/// (each skipped frame's index and reason), the prediction medians and their ratio.
nlohmann::json trackSummary(const TrackSummary& s, const FrameSource& source, int ahead);
/// The same over two sources paired by time: "source2", "skipped2", "unpaired" [camera 1, camera 2].
nlohmann::json trackSummary(const TrackSummary& s, const StereoFrameSource& source, int ahead);
/// What `asv track --json` prints: {"frames": [trackedFrame...], "summary": trackSummary}.
nlohmann::json footageRun(const FootageRun& run, int ahead);

std::string dump(const nlohmann::json& j, int indent = -1);

/// Where the views of a hand-eye solve came from: the file index of each view and the indices
/// that had only one of the two pose files (empty when the poses did not come from files).
struct ViewIndices {
  std::vector<int> indices;
  std::vector<int> no_camera_pose, no_robot_pose;
};

/// The object `asv handeye --json` prints: X and F under their monograms (eMc, rMo; rMc, eMo
/// eye-to-hand), method, residual, per_view, pairs_used / rejected, condition numbers, iterations,
/// noise, indices and skipped_indices; and "uncertainty" when the result has one: 1 sigma of X and F
/// ({"rotation_deg", "translation_mm"} per axis), "correlation" (6x6: rows X's t, theta; columns
/// F's) and "warnings"; for the refined method "noise_model": {"used", "reason", "scores": [{"model",
/// "held_out": {"rotation_deg", "translation_mm"}, "score", "folds_failed"}]} (scores: auto only).
nlohmann::json handEye(const HandEyeResult& r, HandEyeSetup setup, HandEyeMethod method, const ViewIndices& views);

/// One row of `asv compare --json`: {"method", "ok", "time_us", X's monogram, "residual", "error"}
/// or {"method", "ok": false, "time_us", "note"}.
nlohmann::json methodRun(const MethodRun& r, HandEyeSetup setup);

/// Held-out validation: {"folds", "outlier_ratio", "outliers": [file indices], "rows": [{"method",
/// "fixed_pose": "estimated" | "averaged", "median": {"rotation_deg", "translation_mm"} (null when
/// every fold failed), "folds_failed", "note", "per_view": [{"index", "rotation_deg",
/// "translation_mm"} or {"index", "failed": true}]}], "outlier_score": [{"index", "score"}]}.
/// `indices` are the views' file indices (empty: their positions).
nlohmann::json crossValidation(const CrossValidation& cv, const std::vector<int>& indices);

}  // namespace asv::json
