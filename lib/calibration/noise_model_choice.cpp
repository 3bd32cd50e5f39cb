// SPDX-License-Identifier: GPL-2.0-or-later
#include "calibration/noise_model_choice.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "calibration/cross_validation.h"
#include "geometry/error.h"
#include "geometry/units.h"

namespace asv::detail {
namespace {

/// Held-out score of one noise model: K folds (leave-one-out up to 20 views, else view i in fold
/// i mod 10), each solved on the others with the model's own fixed pose, every view's target pose
/// predicted; the medians of the rotation and translation errors and their geometric mean.
HandEyeModelScore scoreModel(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup, HandEyeOptions o,
                             HandEyeNoiseModel model) {
  o.noise_model = model;
  o.method = HandEyeMethod::Refined;
  const std::size_t n = rMe.size(), folds = n <= 20 ? n : 10;
  HandEyeModelScore sc;
  sc.model = model;
  sc.per_view.assign(n, NAN);
  std::vector<double> er, et;
  std::vector<Pose> tr, tc;
  for (std::size_t f = 0; f < folds; ++f) {
    tr.clear();
    tc.clear();
    for (std::size_t i = 0; i < n; ++i) {
      if (i % folds == f) continue;
      tr.push_back(rMe[i]);
      tc.push_back(cMo[i]);
    }
    HandEyeResult r;
    try {
      r = calibrateHandEye(tr, tc, setup, o);
    } catch (const Error&) {
      ++sc.folds_failed;
      continue;
    }
    for (std::size_t k = f; k < n; k += folds) {
      const PoseDistance d = distance(predictTargetPose(rMe[k], r.X, r.F, setup), cMo[k]);
      er.push_back(d.rotation_rad * kDegPerRad);
      et.push_back(d.translation_m * 1e3);
      sc.per_view[k] = std::sqrt(er.back() * et.back());
    }
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t h = v.size() / 2;
    return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
  };
  if (er.empty()) {
    sc.score = INFINITY;
    return sc;
  }
  sc.rotation_deg = median(er);
  sc.translation_mm = median(et);
  sc.score = std::sqrt(sc.rotation_deg * sc.translation_mm);
  return sc;
}

/// P(X >= k) for X ~ Binomial(n, 1/2).
double signTestP(int k, int n) {
  double p = 0.0, c = 1.0;  // c = C(n, i)
  for (int i = 0; i <= n; ++i) {
    if (i >= k) p += c;
    c = c * (n - i) / (i + 1);
  }
  return p / std::pow(2.0, n);
}

}  // namespace

/// The lever-arm model, unless another predicts significantly more held-out views better
/// (HandEyeOptions::auto_significance); among those, the lowest score.
void chooseNoiseModel(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup, const HandEyeOptions& options,
                      HandEyeResult& out) {
  out.noise_model_used = HandEyeNoiseModel::LeverArm;
  if (rMe.size() < 5 || rMe.size() > static_cast<std::size_t>(options.auto_max_views)) {
    std::ostringstream msg;
    msg << "lever-arm without cross-validation: " << rMe.size() << " views (cross-validated for 5 to " << options.auto_max_views << ")";
    out.noise_model_reason = msg.str();
    return;
  }
  for (HandEyeNoiseModel m : {HandEyeNoiseModel::LeverArm, HandEyeNoiseModel::Isotropic, HandEyeNoiseModel::RotationFirst,
                              HandEyeNoiseModel::Linear}) {
    out.model_scores.push_back(scoreModel(rMe, cMo, setup, options, m));
  }
  const double alpha = options.auto_significance / 3.0;  // Bonferroni over the three alternatives
  HandEyeModelScore& lever = out.model_scores.front();
  const HandEyeModelScore* best = nullptr;    // significant and lowest score
  const HandEyeModelScore* closest = nullptr; // the smallest p-value, for the message
  for (HandEyeModelScore& sc : out.model_scores) {
    if (&sc == &lever) continue;
    for (std::size_t k = 0; k < sc.per_view.size(); ++k) {
      if (std::isnan(sc.per_view[k]) || std::isnan(lever.per_view[k])) continue;
      ++sc.views_compared;
      if (sc.per_view[k] < lever.per_view[k]) ++sc.views_better;
    }
    sc.p_value = signTestP(sc.views_better, sc.views_compared);
    if (!closest || sc.p_value < closest->p_value) closest = &sc;
    if (sc.p_value < alpha && sc.score < lever.score && (!best || sc.score < best->score)) best = &sc;
  }
  std::ostringstream msg;
  msg.precision(2);
  const std::size_t folds = rMe.size() <= 20 ? rMe.size() : 10;
  if (!std::isfinite(lever.score)) {
    msg << "lever-arm: no model could be cross-validated (every fold failed)";
  } else if (best) {
    out.noise_model_used = best->model;
    msg << toString(best->model) << ": it predicts " << best->views_better << " of " << best->views_compared
        << " held-out views better than the lever-arm model (" << folds << " folds; sign test p = " << best->p_value << " < " << alpha
        << "), median errors " << best->rotation_deg << " deg / " << best->translation_mm << " mm against " << lever.rotation_deg
        << " / " << lever.translation_mm;
  } else if (!closest) {
    msg << "lever-arm (maximum likelihood): no other model was scored";
  } else {
    msg << "lever-arm (maximum likelihood): no other model predicts held-out views significantly better (" << folds
        << " folds); the closest, " << toString(closest->model) << ", is better on " << closest->views_better << " of "
        << closest->views_compared << " views (sign test p = " << closest->p_value << ", needs < " << alpha << ")";
  }
  out.noise_model_reason = msg.str();
}


}  // namespace asv::detail
