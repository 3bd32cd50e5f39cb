// SPDX-License-Identifier: GPL-2.0-or-later
// The paper's section 5.2 error-sensitivity study (docs/math.md §6): perturb one true parameter, keep
// the exact images, and measure the 3D error over the 325 hemisphere points, for eq 21 and for the
// two-equation least-squares depth. Plus the Fig. 10 analogue (a and b - c).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "paper/reference_setup.h"

namespace asv::paper {

enum class Sweep {
  HandEyeRotation,      ///< degrees added to all three Euler angles of A_TC1 (eMc1)
  FocalLength,          ///< pixels added to all four focal lengths
  InterCameraRotation,  ///< degrees added to all three Euler angles of Q_C2C1
};
const char* toString(Sweep s);  ///< "hand_eye_rotation" | "focal_length" | "inter_camera_rotation"

struct ErrorStats {
  double max_mm = 0, rms_mm = 0, median_mm = 0;
};
ErrorStats errorStats(const ReconstructionReport& r);

struct SweepStep {
  double delta;  ///< deg or px
  ErrorStats paper, robust;
};

/// The reference deltas of docs/math.md §6 (-1..1 deg step 0.2, or -10..10 px step 2.5).
std::vector<double> referenceDeltas(Sweep s);
/// Reconstructs the hemisphere with the perturbed parameter for each delta.
std::vector<SweepStep> runSweep(const ReferenceSetup& truth, Sweep s, const std::vector<double>& deltas);

/// The reconstruction rig and eMc1 with one parameter perturbed by `delta`.
void perturbed(const ReferenceSetup& truth, Sweep s, double delta, StereoRig& rig, Pose& eMc1);

/// Fig. 10 (a, b): eq 21's numerator a and denominator b - c along one latitude circle, for the
/// true rig and for an inter-camera rotation error of `delta_deg`.
struct LatitudeSample {
  double longitude_deg;
  double a_true, den_true, a_perturbed, den_perturbed, error_true_mm, error_perturbed_mm;
};
std::vector<LatitudeSample> latitudeCircle(const ReferenceSetup& truth, double latitude_deg, double delta_deg);

/// Fig. 10 (c): for one hemisphere point, a, b - c and the 3D error (eq 21 and lsq) against the
/// inter-camera rotation error. The point is the first whose b - c changes sign within the deltas.
struct PointSample {
  double delta_deg, a, den, error_paper_mm, error_robust_mm;
};
struct PointStudy {
  std::size_t point_index = 0;
  std::vector<PointSample> samples;
};
PointStudy pointStudy(const ReferenceSetup& truth, const std::vector<double>& deltas_deg);

}  // namespace asv::paper

namespace asv::paper {

/// Coefficient of determination of the least-squares line y = a + b x.
double linearFitR2(const std::vector<double>& x, const std::vector<double>& y);

/// Linearity of a sweep: the smaller R² of the lines fitted to the steps with delta <= 0 and with
/// delta >= 0 (each side may have its own slope), on the max (or the median) error.
double sidedLinearity(const std::vector<SweepStep>& steps, bool robust, bool use_max);

/// Monte Carlo beyond the paper: image noise on the calibration views, both chains.
struct MonteCarloTrial {
  double sigma_px;
  int trial;
  double paper_eMc1_rotation_deg, paper_eMc1_translation_mm, paper_max_mm, paper_median_mm;
  double robust_eMc1_rotation_deg, robust_eMc1_translation_mm, robust_max_mm, robust_median_mm;
};
/// `progress(done, total)` is called after each trial (may be empty). Seeded: trial t at sigma s
/// uses seed + 1000 * s_index + t.
std::vector<MonteCarloTrial> runMonteCarlo(const ReferenceSetup& truth, const std::vector<double>& sigmas_px, int trials,
                                           std::uint64_t seed, const std::function<void(int, int)>& progress = {});

}  // namespace asv::paper
