// SPDX-License-Identifier: GPL-2.0-or-later
#include "paper/study.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/error.h"
#include "numerics/statistics.h"

namespace asv::paper {
namespace {

MonteCarloLevel summarise(const std::vector<MonteCarloTrial>& trials, double sigma) {
  MonteCarloLevel level;
  level.sigma_px = sigma;
  std::vector<double> pr, rr, pm, rm;
  for (const MonteCarloTrial& t : trials) {
    if (t.sigma_px != sigma) continue;
    pr.push_back(t.paper_eMc1_rotation_deg);
    rr.push_back(t.robust_eMc1_rotation_deg);
    pm.push_back(t.paper_max_mm);
    rm.push_back(t.robust_max_mm);
    level.paper.failures += !std::isfinite(t.paper_max_mm);
    level.robust.failures += !std::isfinite(t.robust_max_mm);
  }
  level.trials = static_cast<int>(pr.size());
  level.paper.eMc1_rotation_median_deg = finiteQuantile(pr, 0.5);
  level.paper.max_error_median_mm = finiteQuantile(pm, 0.5);
  level.paper.max_error_p90_mm = finiteQuantile(pm, 0.9);
  level.robust.eMc1_rotation_median_deg = finiteQuantile(rr, 0.5);
  level.robust.max_error_median_mm = finiteQuantile(rm, 0.5);
  level.robust.max_error_p90_mm = finiteQuantile(rm, 0.9);
  return level;
}

}  // namespace

Study runStudy(const ReferenceSetup& setup, const StudyOptions& o) {
  if (o.trials < 0) throw InputError("paper study: trials must be >= 0, got " + std::to_string(o.trials));
  for (double s : o.sigmas_px) {
    if (!(s >= 0) || !std::isfinite(s)) throw InputError("paper study: a pixel noise sigma must be finite and >= 0, got " + std::to_string(s));
  }
  Study st;
  for (Sweep s : {Sweep::HandEyeRotation, Sweep::FocalLength, Sweep::InterCameraRotation}) {
    st.sweeps[s] = runSweep(setup, s, referenceDeltas(s));
  }
  StudyChecks& c = st.checks;
  c.hand_eye_rotation_max_r2_paper = sidedLinearity(st.sweeps[Sweep::HandEyeRotation], false, true);
  c.focal_length_median_r2_paper = sidedLinearity(st.sweeps[Sweep::FocalLength], false, false);
  c.focal_length_max_r2_paper = sidedLinearity(st.sweeps[Sweep::FocalLength], false, true);
  c.inter_camera_median_r2_paper = sidedLinearity(st.sweeps[Sweep::InterCameraRotation], false, false);
  c.inter_camera_max_r2_paper = sidedLinearity(st.sweeps[Sweep::InterCameraRotation], false, true);
  c.inter_camera_max_r2_robust = sidedLinearity(st.sweeps[Sweep::InterCameraRotation], true, true);

  st.latitude = latitudeCircle(setup, o.latitude_deg, o.fig10_delta_deg);
  std::vector<double> deltas;
  for (int i = -50; i <= 50; ++i) deltas.push_back(0.02 * i);
  st.point = pointStudy(setup, deltas);
  double a_min = std::numeric_limits<double>::infinity(), a_max = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < st.point.samples.size(); ++k) {
    a_min = std::min(a_min, st.point.samples[k].a);
    a_max = std::max(a_max, st.point.samples[k].a);
    if (k && st.point.samples[k].den * st.point.samples[k - 1].den < 0) c.fig10_denominator_crosses_zero = true;
  }
  c.fig10_a_relative_variation = (a_max - a_min) / std::max(std::abs(a_max), 1e-300);

  if (o.trials > 0) st.trials = runMonteCarlo(setup, o.sigmas_px, o.trials, o.seed, o.progress);
  for (double s : o.sigmas_px) {
    const MonteCarloLevel level = summarise(st.trials, s);
    if (level.trials > 0) st.monte_carlo.push_back(level);
  }

  const CalibratedRig calibrated = calibrateChain(setup, {Chain::Paper, 0.0, 1});
  st.eMc1_calibrated = calibrated.eMc1;
  st.rMe_reconstruction = setup.robot.forwardKinematics(setup.reconstruction_pose);
  st.reconstruction = reconstructHemisphere(setup, calibrated.rig(), calibrated.eMc1, {StereoMethod::Paper});
  return st;
}

}  // namespace asv::paper
