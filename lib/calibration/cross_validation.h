// SPDX-License-Identifier: GPL-2.0-or-later
// Held-out validation of hand-eye solvers (docs/calibration.md): leave each view out, solve on the
// others, predict the left-out view's target pose from its robot pose, and compare it with the
// measured one. Every method on the same folds; views far out of line are flagged as outliers.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "calibration/hand_eye.h"

namespace asv {

/// The target pose in the camera that a view's robot pose predicts from X and the fixed pose F of
/// the chain A X B = F: cMo = X^-1 A^-1 F, with A = rMe (eye-in-hand: X = eMc, F = rMo) or
/// A = rMe^-1 (eye-to-hand: X = rMc, F = eMo).
Pose predictTargetPose(const Pose& rMe, const Pose& X, const Pose& F, HandEyeSetup setup);

/// ViSP's fixed pose from X: the chordal mean rotation (vpRotationMatrix::mean) and the arithmetic
/// mean translation of A_i X B_i over the views.
Pose averagedFixedPose(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup, const Pose& X);

struct HeldOutError {
  bool ok = false;  ///< false when the fold's solve failed
  double rotation_deg = 0.0, translation_mm = 0.0;  ///< angle and distance between predicted and measured cMo
};

struct CrossValidationRow {
  std::string method;      ///< "asv refined", "ViSP calibrate", ...
  bool fixed_pose_estimated = false;  ///< F from the method itself; false: averaged from the training views
  std::vector<HeldOutError> per_view;  ///< in the order of the input views
  int folds_failed = 0;
  std::string note;        ///< the first failure's reason
  /// Medians over the folds that succeeded (NaN when none did).
  double median_rotation_deg = 0.0, median_translation_mm = 0.0;
};

struct CrossValidationOptions {
  HandEyeOptions asv;           ///< for asv's rows (its refined noise model, pair selection...)
  /// With asv.noise_model Auto: false, the folds use the model Auto chooses on all the views (the
  /// held-out error of the result one gets); true, each fold chooses again (the held-out error of
  /// the selection procedure itself, for benchmarks: N times the cost).
  bool nested_auto = false;
  bool peers = true;            ///< also ViSP and OpenCV
  /// A view is a probable outlier when its held-out error (reference row) exceeds this many times
  /// that row's median, in rotation or in translation (docs/calibration.md justifies the 3).
  double outlier_ratio = 4.0;
};

struct CrossValidation {
  /// rows[0] is the reference: asv's refined method with its own fixed pose; then asv refined with
  /// the averaged fixed pose, asv robust and paper, and (options.peers) ViSP and OpenCV.
  std::vector<CrossValidationRow> rows;
  /// Per view: the larger of its two held-out errors (reference row) over that row's medians. The
  /// outliers are found one at a time, the worst first: the candidate's error over the medians of
  /// the others' held-out errors re-computed without it (a gross outlier in the training sets
  /// inflates the errors of every view solved with it); flagged when above outlier_ratio, then the
  /// next; at most max(1, (n - 4) / 4) views (one of 8: the folds of small sets
  /// are noisy), and 4 always stay. A tested candidate's score is the tested one;
  /// the others' are relative to the last round's medians.
  std::vector<double> outlier_score;
  std::vector<std::size_t> outliers;   ///< flagged views (input positions, ascending)
  double outlier_ratio = 4.0;          ///< the options' threshold
  /// The noise model of asv's refined rows: Auto's choice on all the views (nested_auto false), or
  /// "auto" (each fold chose), or the model given.
  std::string asv_noise_model;
};

/// Throws asv::InputError for fewer than 4 views (a fold needs 3), mismatched counts, a non-finite
/// pose or outlier_ratio <= 1, and asv::DegenerateError when the reference method fails on every fold.
CrossValidation crossValidateHandEye(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup,
                                     const CrossValidationOptions& options = {});

/// What `asv handeye` runs: the solve, held-out validation when asked for (or for a verdict, where a
/// failure is reported, not thrown), and with drop_outliers the solve again without the flagged
/// views and their validation.
struct HandEyeSessionOptions {
  HandEyeOptions solve;
  CrossValidationOptions validation;   ///< its `asv` is `solve`
  bool validate = false;               ///< held-out validation whatever happens
  bool validate_if_possible = false;   ///< the same, a failure kept in `validation_failed`
  bool drop_outliers = false;
};
struct HandEyeSession {
  HandEyeResult result;                          ///< on the views kept
  std::optional<CrossValidation> validation;     ///< on the views as given
  std::optional<CrossValidation> after_drop;     ///< on the views kept, when some were dropped (and 4 remain)
  std::string validation_failed;                 ///< why validate_if_possible's validation failed
  std::vector<int> dropped;                      ///< the dropped views' indices
  std::vector<int> given;                        ///< the indices as given (ascending), dropped ones included
  std::vector<int> kept;                         ///< the indices the result is from
  std::vector<Pose> rMe, cMo;                    ///< the views the result is from
};
/// `indices` name the views (as PosePairs' do). Throws as calibrateHandEye and crossValidateHandEye do.
HandEyeSession runHandEyeSession(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, const std::vector<int>& indices,
                                 HandEyeSetup setup, const HandEyeSessionOptions& options);

/// The views without the flagged ones (positions ascending), for re-solving.
template <class T>
std::vector<T> withoutViews(const std::vector<T>& v, const std::vector<std::size_t>& drop) {
  std::vector<T> out;
  std::size_t d = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (d < drop.size() && drop[d] == i) {
      ++d;
      continue;
    }
    out.push_back(v[i]);
  }
  return out;
}

}  // namespace asv
