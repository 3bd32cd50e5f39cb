// SPDX-License-Identifier: GPL-2.0-or-later
#include "calibration/cross_validation.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>

#include "calibration/peers.h"
#include "geometry/error.h"
#include "geometry/units.h"

namespace asv {
namespace {

double medianOf(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t h = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h), v.end());
  const double upper = v[h];
  if (v.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h)));
}

/// One method on one training set: X and, when the method estimates it, F.
struct FoldSolution {
  bool ok = false;
  std::string note;
  Pose X;
  std::optional<Pose> F;
};
using Solver = std::function<FoldSolution(const std::vector<Pose>&, const std::vector<Pose>&)>;

struct Method {
  std::string name;
  Solver solve;
  std::vector<bool> rows_with_own_F;  ///< one row per entry: F from the method (true) or averaged (false)
};

FoldSolution asvSolve(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup, const HandEyeOptions& o) {
  FoldSolution s;
  try {
    const HandEyeResult r = calibrateHandEye(rMe, cMo, setup, o);
    s.X = r.X;
    s.F = r.F;
    s.ok = true;
  } catch (const Error& e) {
    s.note = e.what();
  }
  return s;
}

/// Each view's held-out error over the medians of the views' errors (of the first `median_of`),
/// the larger of rotation and translation (0 for a failed fold). The medians are floored (1e-9 deg, 1e-9 mm) so that rounding
/// errors of exact data are no outliers.
std::vector<double> outlierScores(const std::vector<HeldOutError>& e, std::size_t median_of = SIZE_MAX) {
  std::vector<double> rot, tr;
  for (std::size_t k = 0; k < e.size() && k < median_of; ++k) {
    const HeldOutError& x = e[k];
    if (!x.ok) continue;
    rot.push_back(x.rotation_deg);
    tr.push_back(x.translation_mm);
  }
  const double mr = std::max(medianOf(rot), 1e-9), mt = std::max(medianOf(tr), 1e-9);
  std::vector<double> out(e.size(), 0.0);
  for (std::size_t k = 0; k < e.size(); ++k) {
    if (e[k].ok) out[k] = std::max(e[k].rotation_deg / mr, e[k].translation_mm / mt);
  }
  return out;
}

}  // namespace

Pose predictTargetPose(const Pose& rMe, const Pose& X, const Pose& F, HandEyeSetup setup) {
  const Pose A_inv = setup == HandEyeSetup::EyeInHand ? rMe.inverse() : rMe;
  return X.inverse() * A_inv * F;
}

Pose averagedFixedPose(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup, const Pose& X) {
  if (rMe.empty() || rMe.size() != cMo.size()) throw InputError("averaged fixed pose: no views or mismatched counts");
  std::vector<Pose> chain;
  chain.reserve(rMe.size());
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < rMe.size(); ++i) {
    const Pose A = setup == HandEyeSetup::EyeInHand ? rMe[i] : rMe[i].inverse();
    chain.push_back(A * X * cMo[i]);
    t += chain.back().t;
  }
  return {chordalMeanRotation(chain), t / static_cast<double>(chain.size())};
}

namespace {
void checkCrossValidationInput(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, const CrossValidationOptions& options) {
  if (rMe.size() != cMo.size()) {
    throw InputError("cross-validation: " + std::to_string(rMe.size()) + " robot poses but " + std::to_string(cMo.size()) +
                     " camera poses");
  }
  if (rMe.size() < 4) {
    throw InputError("cross-validation: at least 4 views are needed (each fold solves on n - 1 >= 3), got " +
                     std::to_string(rMe.size()));
  }
  for (std::size_t i = 0; i < rMe.size(); ++i) {
    if (!rMe[i].q.allFinite() || !rMe[i].t.allFinite() || !cMo[i].q.allFinite() || !cMo[i].t.allFinite()) {
      throw InputError("cross-validation: view " + std::to_string(i) + " has a non-finite pose");
    }
  }
  if (!(options.outlier_ratio > 1.0)) {
    throw InputError("cross-validation: the outlier ratio must be > 1, got " + std::to_string(options.outlier_ratio));
  }
}

/// The methods compared: asv refined first (the reference; with auto and no nested auto, its noise
/// model chosen once, on all views, and named in `asv_model`), asv's linear methods, the peers.
std::vector<Method> crossValidationMethods(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup,
                                           const CrossValidationOptions& options, std::string& asv_model) {
  std::vector<Method> methods;
  asv_model = toString(options.asv.noise_model);
  HandEyeOptions o = options.asv;
  o.method = HandEyeMethod::Refined;
  const bool user = o.rotation_noise_rad > 0.0 && o.translation_noise_m > 0.0;
  if (o.noise_model == HandEyeNoiseModel::Auto && !options.nested_auto && !user) {
    o.noise_model = calibrateHandEye(rMe, cMo, setup, o).noise_model_used;
    asv_model = toString(o.noise_model);
  }
  methods.push_back({"asv refined", [setup, o](const auto& a, const auto& b) { return asvSolve(a, b, setup, o); }, {true, false}});
  for (HandEyeMethod m : {HandEyeMethod::Robust, HandEyeMethod::Paper}) {
    HandEyeOptions ol = options.asv;
    ol.method = m;
    methods.push_back({std::string("asv ") + toString(m),
                       [setup, ol](const auto& a, const auto& b) {
                         FoldSolution s = asvSolve(a, b, setup, ol);
                         s.F.reset();  // the linear methods' F is a mean too: ViSP's, like the peers'
                         return s;
                       },
                       {false}});
  }
  if (!options.peers) return methods;
  for (peers::Peer p : peers::allPeers()) {
    const bool has_F = p == peers::Peer::CvShah || p == peers::Peer::CvLi;
    methods.push_back({peers::toString(p),
                       [setup, p](const auto& a, const auto& b) {
                         const peers::PeerResult r = peers::solve(p, a, b, setup);
                         FoldSolution s;
                         s.ok = r.ok && r.X.q.allFinite() && r.X.t.allFinite();
                         s.note = r.note;
                         s.X = r.X;
                         s.F = r.F;
                         return s;
                       },
                       {has_F}});
  }
  return methods;
}

/// All views but `left_out` (SIZE_MAX: none) of `views`.
void trainingSet(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, const std::vector<std::size_t>& views, std::size_t left_out,
                 std::vector<Pose>& train_rMe, std::vector<Pose>& train_cMo) {
  train_rMe.clear();
  train_cMo.clear();
  for (std::size_t i = 0; i < views.size(); ++i) {
    if (i == left_out) continue;
    train_rMe.push_back(rMe[views[i]]);
    train_cMo.push_back(cMo[views[i]]);
  }
}

HeldOutError heldOutError(const Pose& rMe, const Pose& cMo, const Pose& X, const Pose& F, HandEyeSetup setup) {
  const PoseDistance d = distance(predictTargetPose(rMe, X, F, setup), cMo);
  return {true, d.rotation_rad * kDegPerRad, d.translation_m * 1e3};
}

/// One row per method and F (own or averaged), each view's held-out error and the medians.
std::vector<CrossValidationRow> foldRows(const std::vector<Method>& methods, const std::vector<Pose>& rMe, const std::vector<Pose>& cMo,
                                         HandEyeSetup setup) {
  const std::size_t n = rMe.size();
  std::vector<CrossValidationRow> rows;
  for (const Method& m : methods) {
    for (const bool own : m.rows_with_own_F) {
      CrossValidationRow row;
      row.method = m.name + (own || m.rows_with_own_F.size() == 1 ? "" : " (averaged F)");
      row.fixed_pose_estimated = own;
      row.per_view.resize(n);
      rows.push_back(row);
    }
  }
  std::vector<std::size_t> all(n);
  for (std::size_t k = 0; k < n; ++k) all[k] = k;
  std::vector<Pose> train_rMe, train_cMo;
  for (std::size_t k = 0; k < n; ++k) {
    trainingSet(rMe, cMo, all, k, train_rMe, train_cMo);
    std::size_t row = 0;
    for (const Method& m : methods) {
      const FoldSolution s = m.solve(train_rMe, train_cMo);
      for (const bool own : m.rows_with_own_F) {
        CrossValidationRow& r = rows[row++];
        if (!s.ok || (own && !s.F)) {
          if (r.folds_failed++ == 0) r.note = "view " + std::to_string(k) + " left out: " + (s.note.empty() ? "no solution" : s.note);
          continue;
        }
        r.per_view[k] = heldOutError(rMe[k], cMo[k], s.X, own ? *s.F : averagedFixedPose(train_rMe, train_cMo, setup, s.X), setup);
      }
    }
  }
  for (CrossValidationRow& r : rows) {
    std::vector<double> rot, tr;
    for (const HeldOutError& e : r.per_view) {
      if (!e.ok) continue;
      rot.push_back(e.rotation_deg);
      tr.push_back(e.translation_mm);
    }
    r.median_rotation_deg = medianOf(rot);
    r.median_translation_mm = medianOf(tr);
  }
  return rows;
}

/// The reference method's leave-one-out on `views` (its own F).
std::vector<HeldOutError> leaveOneOut(const Method& reference, const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup,
                                      const std::vector<std::size_t>& views) {
  std::vector<HeldOutError> e(views.size());
  std::vector<Pose> tr_rMe, tr_cMo;
  for (std::size_t f = 0; f < views.size(); ++f) {
    trainingSet(rMe, cMo, views, f, tr_rMe, tr_cMo);
    const FoldSolution s = reference.solve(tr_rMe, tr_cMo);
    if (s.ok && s.F) e[f] = heldOutError(rMe[views[f]], cMo[views[f]], s.X, *s.F, setup);
  }
  return e;
}

/// Flags outliers one at a time, the worst first, each candidate judged against the others'
/// held-out errors without it: a gross outlier in the training sets inflates the errors of every
/// view solved with it (and so the median it is compared with), the more so with long lever arms
/// (eye-to-hand).
void flagOutliers(const Method& reference, const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup,
                  const CrossValidationOptions& options, CrossValidation& out) {
  const std::size_t n = rMe.size();
  std::vector<std::size_t> keep(n);
  for (std::size_t k = 0; k < n; ++k) keep[k] = k;
  std::vector<HeldOutError> errors = out.rows.front().per_view;  // leave-one-out on `keep`
  std::size_t tested = n;  // the last candidate that was not flagged: its score is the tested one
  // At most (n - 4) / 4 views (at least one): with 8 views one, whose removal leaves folds of 6.
  const std::size_t max_flags = std::max<std::size_t>(1, (n - 4) / 4);
  while (out.outliers.size() < max_flags && keep.size() > 4) {
    const std::vector<double> scores = outlierScores(errors);
    const auto worst = static_cast<std::size_t>(std::max_element(scores.begin(), scores.end()) - scores.begin());
    if (!errors[worst].ok) break;
    std::vector<std::size_t> rest = keep;
    rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(worst));
    std::vector<HeldOutError> rest_errors = leaveOneOut(reference, rMe, cMo, setup, rest);
    std::vector<HeldOutError> with_candidate = rest_errors;
    with_candidate.push_back(errors[worst]);
    const double score = outlierScores(with_candidate, rest_errors.size()).back();
    out.outlier_score[keep[worst]] = score;
    if (!(score > options.outlier_ratio)) {
      tested = keep[worst];
      break;
    }
    out.outliers.push_back(keep[worst]);
    keep.swap(rest);
    errors.swap(rest_errors);
  }
  const std::vector<double> scores = outlierScores(errors);
  for (std::size_t f = 0; f < keep.size(); ++f) {
    if (keep[f] != tested) out.outlier_score[keep[f]] = scores[f];
  }
  std::sort(out.outliers.begin(), out.outliers.end());
}
}  // namespace

CrossValidation crossValidateHandEye(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup,
                                     const CrossValidationOptions& options) {
  checkCrossValidationInput(rMe, cMo, options);
  CrossValidation out;
  const std::vector<Method> methods = crossValidationMethods(rMe, cMo, setup, options, out.asv_noise_model);
  out.rows = foldRows(methods, rMe, cMo, setup);
  const CrossValidationRow& ref = out.rows.front();
  if (ref.folds_failed == static_cast<int>(rMe.size())) throw DegenerateError("cross-validation: asv refined failed on every fold: " + ref.note);
  out.outlier_ratio = options.outlier_ratio;
  out.outlier_score = outlierScores(ref.per_view);
  flagOutliers(methods.front(), rMe, cMo, setup, options, out);
  return out;
}

HandEyeSession runHandEyeSession(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, const std::vector<int>& indices,
                                 HandEyeSetup setup, const HandEyeSessionOptions& options) {
  if (indices.size() != rMe.size()) throw InputError("hand-eye session: " + std::to_string(indices.size()) + " indices for " + std::to_string(rMe.size()) + " views");
  HandEyeSession s;
  s.rMe = rMe;
  s.cMo = cMo;
  s.kept = s.given = indices;
  // The solve first: its errors are the ones to report.
  s.result = calibrateHandEye(rMe, cMo, setup, options.solve);
  CrossValidationOptions co = options.validation;
  co.asv = options.solve;
  if (options.validate || options.drop_outliers) {
    s.validation = crossValidateHandEye(rMe, cMo, setup, co);
  } else if (options.validate_if_possible) {
    try {
      s.validation = crossValidateHandEye(rMe, cMo, setup, co);
    } catch (const Error& e) {
      s.validation_failed = e.what();
    }
  }
  if (options.drop_outliers && !s.validation->outliers.empty()) {
    for (std::size_t k : s.validation->outliers) s.dropped.push_back(indices[k]);
    s.rMe = withoutViews(rMe, s.validation->outliers);
    s.cMo = withoutViews(cMo, s.validation->outliers);
    s.kept = withoutViews(indices, s.validation->outliers);
    s.result = calibrateHandEye(s.rMe, s.cMo, setup, options.solve);
    if (s.rMe.size() >= 4) s.after_drop = crossValidateHandEye(s.rMe, s.cMo, setup, co);
  }
  std::sort(s.given.begin(), s.given.end());
  return s;
}

}  // namespace asv
