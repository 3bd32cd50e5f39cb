// SPDX-License-Identifier: GPL-2.0-or-later
// `asv sim-compare`: one scenario run with {pbvs, tracking} x {stereo, mono} (x {gaze, held} for
// camera joints) from N seeded starts (image noise on), on the scenario as given and on the same
// scenario with its target still; and
// the Cramer-Rao bound of the stereo and the monocular pose depth for its rig (docs/tracking.md §5).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "sim/scenario.h"
#include "sim/simulation.h"

namespace asv {

struct ComparisonOptions {
  int seeds = 3;
  double start_spread_deg = 4.0;   ///< each seed moves every initial joint by a uniform draw in +-this
  double noise_sigma = 1.0;        ///< image noise (gray levels) when the scenario has none
};

struct ComparisonRun {
  ControllerKind controller;
  CameraMode cameras;
  /// A scenario with camera joints runs twice per configuration: gaze on (active cameras) and off
  /// (the joints held at their initial angles: the same cameras as a fixed rig). Always true without joints.
  bool gaze = true;
  int seed = 0;
  SimulationResult moving;        ///< the scenario as given (log kept short: see the figures)
  double both_cameras_fraction = NAN;  ///< of its steps, those whose pose came from both cameras
  bool static_converged = false;  ///< the same start with the target still
  double static_settling_s = NAN; ///< simulated time to convergence
  double static_final_translation_mm = NAN, static_final_rotation_deg = NAN;
};

struct ComparisonResult {
  std::vector<ComparisonRun> runs;
  /// 1 sigma of the target depth along camera 1's optical axis from the tag's corners with 1 px of
  /// noise, at the desired pose: Cramer-Rao bound of camera 1 alone and of both cameras.
  double crb_depth_mono_mm_per_px = NAN, crb_depth_stereo_mm_per_px = NAN;
};

/// Runs the comparison (4 x seeds x 2 simulations, twice with camera joints). `progress(done, total)` after each.
ComparisonResult compareControllers(const Scenario& scenario, const ComparisonOptions& options,
                                    const std::function<void(int, int)>& progress = {});

/// One configuration's figures over its seeds: means, and the worst (largest; the smallest for the
/// both-cameras fraction). NaN figures (a run without them) are left out of both.
struct ConfigurationSummary {
  std::string label;  ///< "tracking stereo"; with camera joints "tracking stereo gaze" / "... held"
  int runs = 0, tracked = 0, static_converged = 0;
  double both_cameras_mean = NAN, both_cameras_min = NAN;
  double rms_translation_mm = NAN, worst_rms_translation_mm = NAN, max_translation_mm = NAN, worst_max_translation_mm = NAN;
  double rms_rotation_deg = NAN, worst_rms_rotation_deg = NAN, lost_steps = NAN, worst_lost_steps = NAN, estimate_rms_depth_mm = NAN;
  double static_settling_s = NAN, worst_static_settling_s = NAN, static_final_translation_mm = NAN, worst_static_final_translation_mm = NAN;
  double static_final_rotation_deg = NAN, worst_static_final_rotation_deg = NAN;
};
struct ComparisonSummary {
  std::vector<ConfigurationSummary> configurations;  ///< in the order the runs first name them
  /// Tracking RMS of PBVS over tracking, stereo (active cameras: gaze on); the pose depth error's
  /// stereo / mono ratio, measured on the tracking runs and from the Cramer-Rao bound.
  double pbvs_over_tracking_rms = NAN, depth_ratio_measured = NAN, depth_ratio_bound = NAN;
};
/// The label of a run's configuration (ConfigurationSummary::label).
std::string configurationLabel(const ComparisonRun& run, bool joints);
/// The runs aggregated per configuration; `joints`: the scenario has camera joints.
ComparisonSummary summarizeComparison(const ComparisonResult& result, bool joints);

/// The Cramer-Rao bound of the depth (along camera 1's z) of a square tag of `tag_size_m` at c1Mo,
/// seen by camera 1 alone (stereo false) or by both (c2Mc1), its corners measured with 1 px
/// isotropic noise: sqrt of the z-z element of the inverse Fisher information of the 6-dof pose.
double depthCramerRao(const CameraModel& camera1, const CameraModel& camera2, const Pose& c2Mc1, const Pose& c1Mo, double tag_size_m,
                      bool stereo);

}  // namespace asv
