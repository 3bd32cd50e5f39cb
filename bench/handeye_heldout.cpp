// SPDX-License-Identifier: GPL-2.0-or-later
// Held-out prediction of hand-eye solvers on many synthetic sets (issue 20, section 3): on S seeded
// sets of N views (0.2 deg / 0.5 mm by default), every method's median leave-one-out error of the
// target pose cMo, as a ratio to the best peer's on the same set (the smallest of ViSP's and
// OpenCV's seven), then the median of the ratios over the sets, in rotation and in translation;
// with the ground-truth eMc error beside. The true eMc (fixed pose averaged from the training views,
// as for the peers) is the reference no estimator beats systematically. Also each of the three real
// recordings when their pose files are given (--recording NAME RME_PATTERN CMO_PATTERN [eye-to-hand]).
// Usage: asv_bench_handeye_heldout [--sets S] [--views 8,20] [--noise-deg D] [--noise-mm M] [--markdown FILE]
//                                  [--recording NAME RME CMO in-hand|to-hand]...
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "calibration/cross_validation.h"
#include "calibration/dataset_io.h"
#include "calibration/peers.h"
#include "calibration/synthetic.h"
#include "geometry/units.h"
#include "one_thread.h"

using namespace asv;

namespace {
double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

bool isPeer(const std::string& m) { return m.rfind("asv", 0) != 0 && m != "true eMc" && m != "ideal weights"; }

/// The held-out medians of every method on one set: the cross-validation's rows, the asv noise
/// models' refined rows, and the true X with an averaged fixed pose.
std::map<std::string, std::pair<double, double>> heldOut(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup,
                                                          const Pose* true_X, const std::pair<double, double>* ideal) {
  std::map<std::string, std::pair<double, double>> out;
  CrossValidationOptions nested;
  nested.nested_auto = true;  // the selection procedure's own held-out error
  const CrossValidation all = crossValidateHandEye(rMe, cMo, setup, nested);
  for (const CrossValidationRow& r : all.rows) out[r.method] = {r.median_rotation_deg, r.median_translation_mm};
  for (HandEyeNoiseModel m : {HandEyeNoiseModel::LeverArm, HandEyeNoiseModel::Isotropic, HandEyeNoiseModel::RotationFirst, HandEyeNoiseModel::Linear}) {
    CrossValidationOptions o;
    o.peers = false;
    o.asv.noise_model = m;
    const CrossValidation cv = crossValidateHandEye(rMe, cMo, setup, o);
    out[std::string("asv refined ") + toString(m)] = {cv.rows[0].median_rotation_deg, cv.rows[0].median_translation_mm};
  }
  if (ideal) {  // the generating model's levels: s_t = 2 sigma_t^2 (rMe and cMo), s_r = s_h = sigma_r^2
    CrossValidationOptions o;
    o.peers = false;
    o.asv.rotation_noise_rad = o.asv.hand_rotation_noise_rad = ideal->first * kRadPerDeg;
    o.asv.translation_noise_m = std::sqrt(2.0) * ideal->second * 1e-3;
    const CrossValidation cv = crossValidateHandEye(rMe, cMo, setup, o);
    out["ideal weights"] = {cv.rows[0].median_rotation_deg, cv.rows[0].median_translation_mm};
  }
  if (true_X) {
    std::vector<double> er, et;
    for (std::size_t k = 0; k < rMe.size(); ++k) {
      const std::vector<Pose> tr = withoutViews(rMe, {k}), tc = withoutViews(cMo, {k});
      const Pose F = averagedFixedPose(tr, tc, setup, *true_X);
      const PoseDistance d = distance(predictTargetPose(rMe[k], *true_X, F, setup), cMo[k]);
      er.push_back(d.rotation_rad * kDegPerRad);
      et.push_back(d.translation_m * 1e3);
    }
    out["true eMc"] = {median(er), median(et)};
  }
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  int sets = 30;
  std::vector<int> views{8, 20};
  double noise_deg = 0.2, noise_mm = 0.5;
  std::string markdown;
  struct Recording {
    std::string name, rMe, cMo;
    HandEyeSetup setup;
  };
  std::vector<Recording> recordings;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--sets" && i + 1 < argc) sets = std::max(1, std::atoi(argv[++i]));
    else if (a == "--views" && i + 1 < argc) {
      views.clear();
      std::stringstream ss(argv[++i]);
      std::string item;
      while (std::getline(ss, item, ',')) views.push_back(std::stoi(item));
    } else if (a == "--noise-deg" && i + 1 < argc) noise_deg = std::stod(argv[++i]);
    else if (a == "--noise-mm" && i + 1 < argc) noise_mm = std::stod(argv[++i]);
    else if (a == "--markdown" && i + 1 < argc) markdown = argv[++i];
    else if (a == "--recording" && i + 4 < argc) {
      Recording r{argv[i + 1], argv[i + 2], argv[i + 3], std::string(argv[i + 4]) == "to-hand" ? HandEyeSetup::EyeToHand : HandEyeSetup::EyeInHand};
      recordings.push_back(r);
      i += 4;
    } else {
      std::cerr << "usage: asv_bench_handeye_heldout [--sets S] [--views 8,20] [--noise-deg D] [--noise-mm M] [--markdown FILE]\n"
                   "                                 [--recording NAME RME CMO in-hand|to-hand]...\n";
      return a == "--help" ? 0 : 2;
    }
  }
  const std::string threads = bench::useOneThread();
  std::ostringstream md;
  md << "Held-out prediction (leave one view out, median error of the predicted cMo) on " << sets << " seeded synthetic sets per size, noise "
     << noise_deg << " deg / " << noise_mm << " mm; ratio = the method's median over the best peer's on the same set, then the median over "
     << "the sets; \"at or below\" = sets where the method is at or below the best peer in both. " << threads << ".\n\n";
  for (int n : views) {
    std::map<std::string, std::vector<double>> rr, rt, gr, gt;
    std::map<std::string, int> both, at_median, visp_residual;
    for (int s = 1; s <= sets; ++s) {
      SyntheticHandEyeOptions o = defaultSyntheticOptions();
      o.views = n;
      o.rotation_noise_deg = noise_deg;
      o.translation_noise_mm = noise_mm;
      o.seed = static_cast<std::uint64_t>(1000 + s);
      const SyntheticHandEye d = makeSyntheticHandEye(o);
      const std::pair<double, double> levels{noise_deg, noise_mm};
      const auto h = heldOut(d.rMe, d.cMo, HandEyeSetup::EyeInHand, &d.eMc, &levels);
      double best_r = INFINITY, best_t = INFINITY;
      for (const auto& [m, e] : h) {
        if (!isPeer(m)) continue;
        best_r = std::min(best_r, e.first);
        best_t = std::min(best_t, e.second);
      }
      std::vector<double> pr, pt;  // the peers' medians
      for (const auto& [m, e] : h) {
        if (!isPeer(m)) continue;
        pr.push_back(e.first);
        pt.push_back(e.second);
      }
      const double med_r = median(pr), med_t = median(pt);
      for (const auto& [m, e] : h) {
        rr[m].push_back(e.first / best_r);
        rt[m].push_back(e.second / best_t);
        both[m] += e.first <= best_r && e.second <= best_t ? 1 : 0;
        at_median[m] += e.first <= med_r && e.second <= med_t ? 1 : 0;
      }
      // ViSP's residual of each asv solution (and of the ideal weights' and the truth's) within 1% of ViSP's own.
      HandEyeResult visp_res;
      computeVispResidual(d.rMe, d.cMo, HandEyeSetup::EyeInHand, peers::solve(peers::Peer::Visp, d.rMe, d.cMo, HandEyeSetup::EyeInHand).X,
                          visp_res);
      const auto within = [&](const Pose& X) {
        HandEyeResult res;
        computeVispResidual(d.rMe, d.cMo, HandEyeSetup::EyeInHand, X, res);
        return res.residual_rotation_deg <= 1.01 * visp_res.residual_rotation_deg &&
               res.residual_translation_mm <= 1.01 * visp_res.residual_translation_mm;
      };
      {
        HandEyeOptions ideal;
        ideal.rotation_noise_rad = ideal.hand_rotation_noise_rad = noise_deg * kRadPerDeg;
        ideal.translation_noise_m = std::sqrt(2.0) * noise_mm * 1e-3;
        visp_residual["ideal weights"] += within(calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, ideal).X) ? 1 : 0;
        visp_residual["true eMc"] += within(d.eMc) ? 1 : 0;
      }
      // Ground truth of the asv rows (solved on all views).
      for (HandEyeNoiseModel m : {HandEyeNoiseModel::Auto, HandEyeNoiseModel::LeverArm, HandEyeNoiseModel::Isotropic, HandEyeNoiseModel::RotationFirst, HandEyeNoiseModel::Linear}) {
        HandEyeOptions ho;
        ho.noise_model = m;
        const Pose X = calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, ho).X;
        const PoseDistance e = distance(X, d.eMc);
        const std::string name = m == HandEyeNoiseModel::Auto ? "asv refined" : std::string("asv refined ") + toString(m);
        visp_residual[name] += within(X) ? 1 : 0;
        gr[name].push_back(e.rotation_rad * kDegPerRad);
        gt[name].push_back(e.translation_m * 1e3);
      }
      std::cerr << "N " << n << " set " << s << "\r" << std::flush;
    }
    md << "N = " << n << ":\n\n| method | held-out rotation ratio | held-out translation ratio | at or below the best peer | "
       << "at or below the peers' median | ViSP residual within 1% of ViSP's | eMc error (deg / mm, median) |\n"
       << "|---|---|---|---|---|---|---|\n";
    for (const auto& [m, v] : rr) {
      md << "| " << m << " | " << std::fixed << std::setprecision(4) << median(v) << " | " << median(rt[m]) << " | " << both[m] << " of " << sets
         << " | " << at_median[m] << " of " << sets << " | ";
      if (visp_residual.count(m)) md << visp_residual[m] << " of " << sets;
      md << " | ";
      if (gr.count(m)) md << median(gr[m]) << " / " << median(gt[m]);
      md << " |\n";
    }
    md << "\n";
  }
  for (const Recording& r : recordings) {
    const PosePairs p = readPosePairs(r.rMe, r.cMo);
    const auto h = heldOut(p.rMe, p.cMo, r.setup, nullptr, nullptr);
    std::vector<double> pr, pt;
    for (const auto& [m, e] : h) {
      if (!isPeer(m)) continue;
      pr.push_back(e.first);
      pt.push_back(e.second);
    }
    md << r.name << " (" << p.rMe.size() << " views): the peers' median held-out error " << std::fixed << std::setprecision(4) << median(pr)
       << " deg / " << median(pt) << " mm.\n\n| method | rotation (deg) | translation (mm) | at or below the peers' median in both |\n|---|---|---|---|\n";
    for (const auto& [m, e] : h) {
      md << "| " << m << " | " << e.first << " | " << e.second << " | " << (e.first <= median(pr) && e.second <= median(pt) ? "yes" : "no")
         << " |\n";
    }
    md << "\n";
  }
  std::cerr << "\n";
  std::cout << md.str();
  if (!markdown.empty()) std::ofstream(markdown) << md.str();
  return 0;
}
