// SPDX-License-Identifier: GPL-2.0-or-later
// The whole section 5 study as one result (asv paper sensitivity): the three sweeps of Fig. 7-9
// with their linearity checks, the Fig. 10 analogue, the Monte Carlo with calibration-image noise
// summarised per noise level, and the calibrated reconstruction of Fig. 5/6.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <vector>

#include "paper/pipeline.h"
#include "paper/sensitivity.h"

namespace asv::paper {

struct StudyOptions {
  int trials = 100;  ///< Monte Carlo trials per noise level (0: skip)
  std::uint64_t seed = 1;
  std::vector<double> sigmas_px = {0.1, 0.5, 1.0};
  double latitude_deg = 30.0;      ///< Fig. 10 (a, b): the latitude circle
  double fig10_delta_deg = 0.4;    ///< ... and its inter-camera rotation error
  std::function<void(int, int)> progress;  ///< Monte Carlo trials done, of total (may be empty)
};

/// What the paper's figures claim, measured (docs/math.md §6): R² of the sides of each sweep
/// (sidedLinearity) and the Fig. 10 properties.
struct StudyChecks {
  double hand_eye_rotation_max_r2_paper = 0, focal_length_median_r2_paper = 0, focal_length_max_r2_paper = 0;
  double inter_camera_median_r2_paper = 0, inter_camera_max_r2_paper = 0, inter_camera_max_r2_robust = 0;
  double fig10_a_relative_variation = 0;  ///< (max a - min a) / |max a| over the point's deltas
  bool fig10_denominator_crosses_zero = false;
};

/// One noise level of the Monte Carlo: medians and 90th percentiles over the trials of each chain.
struct MonteCarloLevel {
  struct Chain {
    double eMc1_rotation_median_deg = 0, max_error_median_mm = 0, max_error_p90_mm = 0;
    int failures = 0;  ///< trials whose reconstruction was not finite
  };
  double sigma_px = 0;
  int trials = 0;
  Chain paper, robust;
};

struct Study {
  std::map<Sweep, std::vector<SweepStep>> sweeps;  ///< every Sweep, on referenceDeltas
  StudyChecks checks;
  std::vector<LatitudeSample> latitude;            ///< Fig. 10 (a, b)
  PointStudy point;                                ///< Fig. 10 (c), deltas -1 .. 1 deg step 0.02
  std::vector<MonteCarloTrial> trials;
  std::vector<MonteCarloLevel> monte_carlo;        ///< one per sigma with trials
  ReconstructionReport reconstruction;             ///< the paper's chain, eq 21 (Fig. 5/6)
  Pose eMc1_calibrated, rMe_reconstruction;        ///< to map it into {R}
};

/// Throws asv::InputError for trials < 0 or a sigma that is negative or not finite.
Study runStudy(const ReferenceSetup& setup, const StudyOptions& options);

}  // namespace asv::paper
