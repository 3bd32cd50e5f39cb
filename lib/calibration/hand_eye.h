// SPDX-License-Identifier: GPL-2.0-or-later
// Hand-eye calibration AX = XB in quaternion form (docs/math.md §3, eq 10-17) and beyond.
//
// Both set-ups are one problem: a chain A_i X B_i = F that holds for every view i.
//   eye-in-hand:  rMe_i * eMc * cMo_i = rMo   (A = rMe, X = eMc, B = cMo, F = rMo)
//   eye-to-hand:  eMr_i * rMc * cMo_i = eMo   (A = rMe^-1, X = rMc, B = cMo, F = eMo)
// Motion pairs (i, j) give G X = X H with G = A_j^-1 A_i (the hand's motion) and H = B_j B_i^-1
// (the camera's), eq 10.
#pragma once

#include <string>
#include <optional>
#include <string>
#include <vector>

#include "geometry/pose.h"

namespace asv {

enum class HandEyeMethod {
  Paper,    ///< eq 14-17 exactly: Z = tan(omega/2) S_X by least squares (singular at omega = 180 deg)
  Robust,   ///< quaternion as the null vector of the stacked (L(Q_G) - R(Q_H)) q = 0; no singularity
  Refined,  ///< Robust, then Gauss-Newton on the absolute chain A_i X B_i = F over all views
};
enum class HandEyeSetup { EyeInHand, EyeToHand };

/// Noise model of the refinement's weights (when the noise levels are not given).
enum class HandEyeNoiseModel {
  /// The default: the one of the four models below whose solutions predict held-out views best
  /// (cross-validated target poses, HandEyeResult::model_scores), the lever-arm model unless
  /// another predicts significantly more held-out views better (HandEyeOptions::auto_significance); the lever-arm model
  /// without cross-validation below 5 or above auto_max_views views. docs/calibration.md.
  Auto,
  /// Per-view covariance r_i ~ N(0, C_i): isotropic translation and rotation noise plus rotation
  /// noise at the hand whose lever arm (the hand's position in the target frame) couples it into
  /// translation; the three levels are estimated by maximum likelihood of the residuals (exact per
  /// view, see estimateNoiseLevels in hand_eye.cpp) and reported. Best on synthetic data.
  LeverArm,
  /// One sigma for translation, one for rotation: minimises (a weighted form of) ViSP's rMo spread.
  Isotropic,
  /// Rotation first: the chain's rotations alone fix the rotations of X and F (weighted 1e8 above
  /// the translations, sigma_r = 1e-4 rad per metre of sigma_t), then the translations follow by
  /// least squares. The lexicographic minimum of ViSP's (rotation, translation) rMo spread.
  RotationFirst,
  /// No refinement: the linear (robust) solution, F the mean of the chain. Its uncertainty is the
  /// lever-arm model's at that solution.
  Linear,
};

const char* toString(HandEyeMethod m);
const char* toString(HandEyeNoiseModel m);
HandEyeNoiseModel parseHandEyeNoiseModel(const std::string& name);  ///< auto | lever-arm | isotropic | rotation-first | linear
HandEyeMethod parseHandEyeMethod(const std::string& name);  ///< paper | robust | refined

struct HandEyeOptions {
  HandEyeMethod method = HandEyeMethod::Refined;
  HandEyeNoiseModel noise_model = HandEyeNoiseModel::Auto;
  bool all_pairs = true;           ///< all pairs i < j (as ViSP and OpenCV); false: consecutive views only
  /// Pair selection, so that the cost is linear in the number of views n: all pairs i < j while
  /// n <= 2 max_partners + 1 (65 views by default: every bench cell); beyond, view i is paired with
  /// the views i + s for at most max_partners strides s growing geometrically from 1 to n - 1
  /// (pairsFor). The motion pairs are never stored: the linear systems are accumulated.
  int max_partners = 32;
  double min_rotation_deg = 2.0;   ///< motion pairs rotating less are rejected (axis ill-defined)
  double max_rotation_deg = 178.0; ///< ... or more (sign of Q_G vs Q_H ambiguous)
  /// Noise levels weighting rotation against translation in the refinement; <= 0: estimated from
  /// the residuals.
  double rotation_noise_rad = 0.0;
  double translation_noise_m = 0.0;
  double hand_rotation_noise_rad = 0.0;  ///< rotation noise of the hand pose (lever-armed to the target)
  int max_iterations = 20;
  /// Auto: another model replaces the lever-arm one only when it predicts more held-out views better
  /// than chance allows: one-sided sign test of the per-view errors at this level, Bonferroni-
  /// corrected for the three alternatives (a choice by the median alone was measured to add
  /// selection noise: docs/calibration.md).
  double auto_significance = 0.05;
  int auto_max_views = 200;  ///< Auto: above, the lever-arm model without cross-validation (K solves per model)
};

/// One noise model's held-out prediction (Auto): medians over the views of the errors of the
/// target pose cMo predicted by the solution of the folds without the view, and their geometric
/// mean (the score, inf when every fold failed); against the lever-arm model, the views it predicts
/// better (per-view geometric mean of the two errors) and the one-sided sign test's p-value.
struct HandEyeModelScore {
  HandEyeNoiseModel model = HandEyeNoiseModel::LeverArm;
  double rotation_deg = 0.0, translation_mm = 0.0, score = 0.0;
  int folds_failed = 0;
  int views_better = 0, views_compared = 0;
  double p_value = 1.0;
  std::vector<double> per_view;  ///< per-view score (NaN: its fold failed)
};

struct ViewResidual {
  double rotation_deg = 0.0;    ///< angle between this view's F_i = A_i X B_i and the mean
  double translation_mm = 0.0;  ///< distance between the translations of F_i and the mean
};

/// Each pose's rotation angle and translation distance from `mean`, and the RMS of each over the
/// poses (ViSP's "mean residual" figure when `mean` is the poses' mean). Throws asv::InputError for no poses.
struct Spread {
  std::vector<ViewResidual> per_view;
  double rotation_rms_deg = 0.0, translation_rms_mm = 0.0;
};
Spread spreadAbout(const Pose& mean, const std::vector<Pose>& poses);

/// First-order 1-sigma uncertainty of a refined result, from the information matrix of the chain
/// rMe_i X cMo_i = F at the fitted noise levels (its inverse is the estimate's covariance).
struct HandEyeUncertainty {
  /// Covariance of (v_X, w_X, v_F, w_F), with X <- X exp([v, w]): w is theta-u of X_true^-1 X in
  /// X's child frame (the camera for eMc), v the translation in the same axes; F likewise.
  Eigen::Matrix<double, 12, 12> covariance = Eigen::Matrix<double, 12, 12>::Zero();
  /// 1 sigma per axis: rotations of theta-u(X_true^-1 X) in X's child frame, translations of X's
  /// translation in its parent frame ({E} for eMc, {R} for rMc); F likewise (rMo: {o}, {R}).
  Eigen::Vector3d X_rotation_deg = Eigen::Vector3d::Zero(), X_translation_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d F_rotation_deg = Eigen::Vector3d::Zero(), F_translation_mm = Eigen::Vector3d::Zero();
  /// Correlation of X's (translation, rotation) with F's, in the axes of the sigmas above.
  Eigen::Matrix<double, 6, 6> correlation_XF = Eigen::Matrix<double, 6, 6>::Zero();
  /// A direction the motions barely determine (its sigma more than 5x the best-determined one), named.
  std::vector<std::string> warnings;
};

struct HandEyeResult {
  Pose X;  ///< eMc (eye-in-hand) or rMc (eye-to-hand)
  Pose F;  ///< rMo (eye-in-hand) or eMo (eye-to-hand)
  /// ViSP's "mean residual": RMS over the views of ViewResidual, with the rotation mean of
  /// vpRotationMatrix::mean and the arithmetic mean of the translations, of rMo_i (eye-in-hand) or
  /// of rMc_i (eye-to-hand, as ViSP 3.7); see computeVispResidual.
  double residual_rotation_deg = 0.0, residual_translation_mm = 0.0;
  std::vector<ViewResidual> per_view;
  long long pairs_used = 0;
  long long pairs_rejected = 0;          ///< rotation below min_rotation_deg or above max_rotation_deg
  double condition_rotation = 0.0;     ///< of the linear rotation system (sigma_max / sigma_rank)
  double condition_translation = 0.0;  ///< of the linear translation system
  int iterations = 0;                  ///< refinement iterations (0 for the linear methods)
  /// The noise levels of the uncertainty: the refinement's (estimated or given); for rotation-first
  /// and linear, whose weights are not noise levels, the lever-arm model's fitted at the solution.
  double rotation_noise_rad = 0.0, translation_noise_m = 0.0;
  double hand_rotation_noise_rad = 0.0;  ///< ... (lever-armed part)
  /// The refined method: the noise model that gave X (Auto's choice), with why, and Auto's scores.
  HandEyeNoiseModel noise_model_used = HandEyeNoiseModel::LeverArm;
  std::string noise_model_reason;
  std::vector<HandEyeModelScore> model_scores;
  /// The refined method (every noise model); none for the linear methods (paper, robust).
  std::optional<HandEyeUncertainty> uncertainty;
};

/// The strides s >= 1 with which each view i is paired with view i + s (< n), by the rule of
/// HandEyeOptions::max_partners (all pairs: 1 ... n - 1; consecutive: 1). Throws asv::InputError for
/// max_partners < 1.
std::vector<std::size_t> pairStrides(std::size_t n, const HandEyeOptions& options);

/// Throws asv::InputError for no views, mismatched counts or non-finite poses, and
/// asv::DegenerateError (with the reason) for fewer than 3 views, fewer than two informative
/// motions or parallel rotation axes.
HandEyeResult calibrateHandEye(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup,
                               const HandEyeOptions& options = {});

/// The spread of the chain A_i X B_i (as ViSP computes its residual): fills residual_* and
/// per_view of `result`.
void computeChainResidual(const std::vector<Pose>& A, const Pose& X, const std::vector<Pose>& B, HandEyeResult& result);

/// The rotation mean ViSP's residual uses (vpRotationMatrix::mean): the rotation nearest, in the
/// Frobenius norm, to the arithmetic mean of the rotation matrices of `poses` (not empty).
Quaternion chordalMeanRotation(const std::vector<Pose>& poses);

/// ViSP's published residual for either set-up: eye-in-hand, the spread of rMo_i = rMe_i eMc cMo_i;
/// eye-to-hand (ViSP 3.7), the spread of the fixed camera's estimates rMc_i = rMe_i eMo cMo_i^-1
/// with eMo the mean of eMr_i rMc cMo_i. `X` is eMc, resp. rMc.
void computeVispResidual(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup, const Pose& X,
                         HandEyeResult& result);

}  // namespace asv
