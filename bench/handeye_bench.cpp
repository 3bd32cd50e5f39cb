// SPDX-License-Identifier: GPL-2.0-or-later
// Hand-eye calibration, side by side in one run: asv (paper, robust, refined) against ViSP's
// vpHandEyeCalibration and OpenCV's calibrateHandEye / calibrateRobotWorldHandEye.
//  1. accuracy: median eMc error over T trials per cell of views x noise x hand-eye rotation;
//  2. the Panda recording: ViSP's rMo residual for every method;
//  3. the coverage of the default solve's 1-sigma uncertainty per cell (within 1 and 2 sigma);
//  4. speed at N = 20: median time per solve, as ratios to OpenCV TSAI and ViSP, on one thread
//     (OpenCV, OpenMP, Eigen and OpenBLAS set to one thread first; the setting is printed).
// The peers: ViSP's calibrate and OpenCV's seven (five calibrateHandEye methods, two
// calibrateRobotWorldHandEye): eight (lib/calibration/peers.h), the bench prints the count.
// Every cell also runs "asv refined" given the true noise levels ("ideal weights"): the maximum-
// likelihood estimate of the generating model, the accuracy no estimator beats systematically,
// and with T > 20 the trials are split into blocks of 20 to count how often each would meet the
// "at or below the best peer in every cell" goal at 20 trials.
// Usage: asv_bench_handeye [--trials T] [--markdown FILE] [--csv FILE] [--no-mallopt]
//   --csv: one row per cell and method (median errors), the data of bench/run.sh's plot
//   --no-mallopt: glibc's default allocator settings instead of the asv executable's
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "calibration/compare.h"
#include "calibration/dataset_io.h"
#include "calibration/peers.h"
#include "calibration/synthetic.h"
#include "geometry/units.h"
#include "numerics/timing.h"
#include "one_thread.h"

using namespace asv;

namespace {
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}

const char* const kIdeal = "ideal weights";  // asv refined with the true noise levels: a reference, not a peer

struct Cell {
  std::map<std::string, std::vector<double>> er, et;  // per method, per trial
};

std::vector<double> slice(const std::vector<double>& v, std::size_t begin, std::size_t count) {
  return {v.begin() + static_cast<std::ptrdiff_t>(begin), v.begin() + static_cast<std::ptrdiff_t>(begin + count)};
}

/// Whether `method`'s medians over trials [begin, begin + count) are at or below every peer's.
bool atOrBelowBestPeer(const Cell& c, const std::string& method, std::size_t begin, std::size_t count) {
  const double r = median(slice(c.er.at(method), begin, count)), t = median(slice(c.et.at(method), begin, count));
  for (const auto& [name, v] : c.er) {
    if (name.rfind("asv", 0) == 0 || name == kIdeal) continue;
    if (median(slice(v, begin, count)) < r || median(slice(c.et.at(name), begin, count)) < t) return false;
  }
  return true;
}
}  // namespace

int main(int argc, char** argv) {
  const auto start = std::chrono::steady_clock::now();
  const std::string threads = bench::useOneThread();
  int trials = 20;
  bool use_mallopt = true;
  std::string markdown, csv_file;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--trials" && i + 1 < argc) trials = std::max(1, std::atoi(argv[++i]));
    else if (a == "--markdown" && i + 1 < argc) markdown = argv[++i];
    else if (a == "--csv" && i + 1 < argc) csv_file = argv[++i];
    else if (a == "--no-mallopt") use_mallopt = false;
    else {
      std::cerr << "usage: asv_bench_handeye [--trials T] [--markdown FILE] [--csv FILE] [--no-mallopt]\n";
      return a == "--help" ? 0 : 2;
    }
  }
  if (use_mallopt) {
    // The asv executable's allocator settings (app/main.cpp): without them glibc returns and re-faults
    // the peers' large buffers on every solve, and their times depend on what ran before.
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
  }
  std::cerr << "asv_bench_handeye: " << threads << "\n";
  const std::size_t n_peers = peers::allPeers().size();
  const auto n_opencv = std::count_if(peers::allPeers().begin(), peers::allPeers().end(),
                                      [](peers::Peer p) { return std::string(peers::toString(p)).rfind("OpenCV", 0) == 0; });
  std::ostringstream md;
  md << std::fixed;
  md << "### Accuracy (median eMc error over " << trials
     << " seeded trials; synthetic views on a hemisphere 0.4-0.6 m from the target, consecutive relative rotations 10-40 deg, "
        "Gaussian noise of the given sigma per axis on every rMe and cMo)\n\n"
     << "| eMc rotation | N | noise (deg / mm) | asv refined (deg / mm) | best peer rotation | best peer translation | asv robust | ideal weights | at or below both | paired: trials refined <= that peer (rot / trans) |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  std::ostringstream csv;
  csv << "emc_rotation_deg,views,noise_deg,noise_mm,method,median_rotation_deg,median_translation_mm\n";
  int cells = 0, wins = 0, ideal_wins = 0;
  // The ideal weights' margin below the best peer's median, 1 - ideal / best peer, per cell.
  double margin_r_min = INFINITY, margin_r_max = -INFINITY, margin_t_min = INFINITY, margin_t_max = -INFINITY;
  std::vector<Cell> all_cells;
  std::ostringstream coverage;  // of the default solve's 1 sigma, per cell
  coverage << "### Uncertainty coverage (the default solve's 1 sigma per axis against the true error, per cell)\n\n"
           << "Per trial 12 per-axis errors: theta-u of eMc_true^-1 eMc and of rMo_true^-1 rMo, the translations of eMc in {E} and "
              "of rMo in {R}; the share within 1 sigma (68% for a calibrated sigma) and within 2 sigma (95%).\n\n"
           << "| eMc rotation | N | noise (deg / mm) | within 1 sigma | within 2 sigma |\n|---|---|---|---|---|\n";
  for (double angle : {5.0, 170.0, 180.0}) {
    for (int n : {5, 10, 20, 50}) {
      for (const auto& noise : {std::pair<double, double>{0.05, 0.05}, {0.2, 0.5}, {1.0, 2.0}}) {
        Cell cell;
        auto& er = cell.er;
        auto& et = cell.et;
        int in1 = 0, in2 = 0, axes = 0;
        for (int t = 0; t < trials; ++t) {
          SyntheticHandEyeOptions o = defaultSyntheticOptions();
          o.views = n;
          o.eMc = syntheticEMc(angle);
          o.rotation_noise_deg = noise.first;
          o.translation_noise_mm = noise.second;
          o.seed = 1000 + static_cast<std::uint64_t>(t);
          const SyntheticHandEye d = makeSyntheticHandEye(o);
          for (const MethodRun& r : compareHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, 1, d.eMc)) {
            er[r.name].push_back(r.ok ? *r.error_rotation_deg : 180.0);
            et[r.name].push_back(r.ok ? *r.error_translation_mm : 1e4);
          }
          HandEyeOptions ideal;  // the generating model: s_t = 2 sigma_t^2 (rMe and cMo), s_r = s_h = sigma_r^2
          ideal.rotation_noise_rad = ideal.hand_rotation_noise_rad = noise.first * M_PI / 180.0;
          ideal.translation_noise_m = std::sqrt(2.0) * noise.second * 1e-3;
          const HandEyeResult r = calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, ideal);
          er[kIdeal].push_back(angularDistance(r.X.q, d.eMc.q) * kDegPerRad);
          et[kIdeal].push_back((r.X.t - d.eMc.t).norm() * 1e3);
          const HandEyeResult def = calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand);
          if (def.uncertainty) {
            const HandEyeUncertainty& u = *def.uncertainty;
            const Eigen::Vector3d e[4] = {(d.eMc.q.conjugate() * def.X.q).toRotationVector() * kDegPerRad, (def.X.t - d.eMc.t) * 1e3,
                                          (d.rMo.q.conjugate() * def.F.q).toRotationVector() * kDegPerRad, (def.F.t - d.rMo.t) * 1e3};
            const Eigen::Vector3d sig[4] = {u.X_rotation_deg, u.X_translation_mm, u.F_rotation_deg, u.F_translation_mm};
            for (int a = 0; a < 4; ++a) {
              for (int k = 0; k < 3; ++k) {
                in1 += std::abs(e[a][k]) <= sig[a][k] ? 1 : 0;
                in2 += std::abs(e[a][k]) <= 2.0 * sig[a][k] ? 1 : 0;
                ++axes;
              }
            }
          }
        }
        coverage << "| " << static_cast<int>(angle) << " | " << n << " | " << std::fixed << std::setprecision(2) << noise.first << " / " << noise.second
                 << " | " << std::setprecision(1) << 100.0 * in1 / std::max(axes, 1) << "% | " << 100.0 * in2 / std::max(axes, 1) << "% |\n";
        for (const auto& [name, v] : er) {
          csv << angle << "," << n << "," << noise.first << "," << noise.second << "," << name << "," << median(v) << ","
              << median(et[name]) << "\n";
        }
        std::string best_r_name, best_t_name;
        double best_r = INFINITY, best_t = INFINITY;
        for (const auto& [name, v] : er) {
          if (name.rfind("asv", 0) == 0 || name == kIdeal) continue;
          if (median(v) < best_r) { best_r = median(v); best_r_name = name; }
          if (median(et[name]) < best_t) { best_t = median(et[name]); best_t_name = name; }
        }
        const double ar = median(er["asv refined"]), at = median(et["asv refined"]);
        margin_r_min = std::min(margin_r_min, 1.0 - median(er[kIdeal]) / best_r);
        margin_r_max = std::max(margin_r_max, 1.0 - median(er[kIdeal]) / best_r);
        margin_t_min = std::min(margin_t_min, 1.0 - median(et[kIdeal]) / best_t);
        margin_t_max = std::max(margin_t_max, 1.0 - median(et[kIdeal]) / best_t);
        const bool win = atOrBelowBestPeer(cell, "asv refined", 0, static_cast<std::size_t>(trials));
        int paired_r = 0, paired_t = 0;  // same data for every method: count the trials asv wins
        for (int t = 0; t < trials && !best_r_name.empty() && !best_t_name.empty(); ++t) {
          paired_r += er["asv refined"][static_cast<std::size_t>(t)] <= er[best_r_name][static_cast<std::size_t>(t)];
          paired_t += et["asv refined"][static_cast<std::size_t>(t)] <= et[best_t_name][static_cast<std::size_t>(t)];
        }
        ++cells;
        wins += win;
        ideal_wins += atOrBelowBestPeer(cell, kIdeal, 0, static_cast<std::size_t>(trials));
        md << "| " << std::setprecision(0) << angle << " | " << n << " | " << std::setprecision(2) << noise.first << " / " << noise.second
           << " | " << std::setprecision(4) << ar << " / " << at << " | " << best_r << " (" << best_r_name << ") | " << best_t << " ("
           << best_t_name << ") | " << median(er["asv robust"]) << " / " << median(et["asv robust"]) << " | " << median(er[kIdeal]) << " / "
           << median(et[kIdeal]) << " | " << (win ? "yes" : "no")
           << " | " << paired_r << " / " << paired_t << " of " << trials << " |\n";
        all_cells.push_back(std::move(cell));
        std::cerr << "." << std::flush;
      }
    }
  }
  md << "\nPeers: " << n_peers << " (" << n_peers - static_cast<std::size_t>(n_opencv) << " ViSP, " << n_opencv << " OpenCV); the best peer of a cell is the smallest of their "
     << n_peers << " medians.\n\n"
     << "asv refined at or below the best peer in both rotation and translation: " << wins << " of " << cells
     << " cells (ideal weights: " << ideal_wins << " of " << cells << ").\n\n"
     << std::setprecision(1) << "Ideal weights below the best peer (1 - ideal / best peer, over the cells): rotation " << 100 * margin_r_min
     << "% to " << 100 * margin_r_max << "%, translation " << 100 * margin_t_min << "% to " << 100 * margin_t_max << "%.\n\n";
  constexpr int kBlock = 20;
  if (trials > kBlock && trials % kBlock == 0) {
    // The goal as stated, at 20 trials per cell, on each of trials / 20 disjoint sets of trials.
    md << "#### The same trials as " << trials / kBlock << " disjoint runs of " << kBlock << " trials per cell\n\n"
       << "| run (trials) | asv refined: cells at or below the best peer | ideal weights: cells at or below the best peer |\n|---|---|---|\n";
    int refined_all = 0, ideal_all = 0;
    for (int b = 0; b < trials / kBlock; ++b) {
      int nr = 0, ni = 0;
      for (const Cell& c : all_cells) {
        nr += atOrBelowBestPeer(c, "asv refined", static_cast<std::size_t>(b * kBlock), kBlock);
        ni += atOrBelowBestPeer(c, kIdeal, static_cast<std::size_t>(b * kBlock), kBlock);
      }
      refined_all += nr == cells;
      ideal_all += ni == cells;
      md << "| " << b * kBlock << "-" << (b + 1) * kBlock - 1 << " | " << nr << " of " << cells << " | " << ni << " of " << cells << " |\n";
    }
    md << "\nAll " << cells << " cells met in " << refined_all << " of " << trials / kBlock << " runs (asv refined) and "
       << ideal_all << " of " << trials / kBlock << " (ideal weights).\n\n";
  }

  const std::string dir = std::string(ASV_DATASETS_DIR) + "/visp-3.5-panda-poses/";
  try {
    const PosePairs p = readPosePairs(dir + "pose_fPe_%d.yaml", dir + "pose_cPo_%d.yaml");
    md << "### Panda recording (ViSP 3.5 tutorial data, " << p.indices.size() << " views): mean rMo residual as ViSP computes it\n\n"
       << "| method | rotation (deg) | translation (mm) |\n|---|---|---|\n";
    const MethodRun* best_r = nullptr;  // the peers' smallest residuals
    const MethodRun* best_t = nullptr;
    const std::vector<MethodRun> panda = compareHandEye(p.rMe, p.cMo, HandEyeSetup::EyeInHand, 1);
    for (const MethodRun& r : panda) {
      md << "| " << r.name << " | " << std::setprecision(4) << r.residual_rotation_deg << " | " << r.residual_translation_mm << " |\n";
      if (r.name.rfind("asv", 0) == 0 || !r.ok) continue;
      if (!best_r || r.residual_rotation_deg < best_r->residual_rotation_deg) best_r = &r;
      if (!best_t || r.residual_translation_mm < best_t->residual_translation_mm) best_t = &r;
    }
    std::ostringstream vs_best;
    // The default (auto: maximum likelihood) is the table's "asv refined"; the other two are added.
    for (HandEyeNoiseModel m : {HandEyeNoiseModel::Auto, HandEyeNoiseModel::Isotropic, HandEyeNoiseModel::RotationFirst}) {
      HandEyeOptions o;
      o.noise_model = m;
      const HandEyeResult r = calibrateHandEye(p.rMe, p.cMo, HandEyeSetup::EyeInHand, o);
      if (m != HandEyeNoiseModel::Auto) {
        md << "| asv refined, " << toString(m) << " noise model | " << std::setprecision(6) << r.residual_rotation_deg << " | "
           << std::setprecision(4) << r.residual_translation_mm << " |\n";
      }
      if (best_r && best_t) {
        vs_best << "asv refined, " << toString(m) << " noise model, minus the best peer: rotation " << std::scientific << std::setprecision(2)
                << r.residual_rotation_deg - best_r->residual_rotation_deg << " deg (" << best_r->name << " "
                << std::fixed << std::setprecision(6) << best_r->residual_rotation_deg << "), translation " << std::setprecision(4)
                << r.residual_translation_mm - best_t->residual_translation_mm << " mm (" << best_t->name << " "
                << best_t->residual_translation_mm << ").\n\n";
      }
    }
    md << "\n" << vs_best.str();
  } catch (const std::exception& e) {
    md << "Panda recording not found (" << e.what() << ")\n\n";
  }

  SyntheticHandEyeOptions o = defaultSyntheticOptions();
  o.views = 20;
  o.rotation_noise_deg = 0.2;
  o.translation_noise_mm = 0.5;
  const SyntheticHandEye d = makeSyntheticHandEye(o);
  const std::vector<MethodRun> runs = compareHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, 31, d.eMc);
  double t_tsai = 1, t_visp = 1;
  for (const MethodRun& r : runs) {
    if (r.name == "OpenCV TSAI") t_tsai = r.time_us;
    if (r.name == "ViSP calibrate") t_visp = r.time_us;
  }
  md << coverage.str() << "\n";
  md << "### Speed at N = 20 (median of 31 solves, one thread)\n\n"
     << "Run with " << threads << "; allocator: " << (use_mallopt ? "the asv executable's mallopt settings" : "glibc defaults (--no-mallopt)")
     << ".\n\n| method | time per solve (us) | vs OpenCV TSAI | vs ViSP |\n|---|---|---|---|\n";
  for (const MethodRun& r : runs) {
    md << "| " << r.name << (r.name == "asv refined" ? " (auto: 4 noise models cross-validated)" : "") << " | " << std::setprecision(1)
       << r.time_us << " | " << std::setprecision(3) << r.time_us / t_tsai << " | " << std::setprecision(4) << r.time_us / t_visp << " |\n";
    if (r.name == "asv refined") {  // the solve itself, without auto's model selection
      HandEyeOptions lever;
      lever.noise_model = HandEyeNoiseModel::LeverArm;
      const double us = 1e6 * medianSeconds(31, [&](int) { (void)calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand, lever); });
      md << "| asv refined lever-arm | " << std::setprecision(1) << us << " | " << std::setprecision(3) << us / t_tsai << " | "
         << std::setprecision(4) << us / t_visp << " |\n";
    }
  }
  std::cerr << "\nasv_bench_handeye: " << std::fixed << std::setprecision(0)
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() << " s\n";
  std::cout << md.str();
  if (!markdown.empty()) std::ofstream(markdown) << md.str();
  if (!csv_file.empty()) std::ofstream(csv_file) << csv.str();
  return 0;
}
