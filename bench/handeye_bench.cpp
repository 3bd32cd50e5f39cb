// SPDX-License-Identifier: GPL-2.0-or-later
// Hand-eye calibration, side by side in one run: asv (paper, robust, refined) against ViSP's
// vpHandEyeCalibration and OpenCV's calibrateHandEye / calibrateRobotWorldHandEye.
//  1. accuracy: median eMc error over T trials per cell of views x noise x hand-eye rotation;
//  2. the Panda recording: ViSP's rMo residual for every method;
//  3. speed at N = 20: median time per solve, as ratios to OpenCV TSAI and ViSP.
// Usage: asv_bench_handeye [--trials T] [--markdown FILE] [--csv FILE]
//   --csv: one row per cell and method (median errors), the data of bench/run.sh's plot
#include <algorithm>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "calibration/compare.h"
#include "calibration/dataset_io.h"
#include "calibration/synthetic.h"

using namespace asv;

namespace {
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}
}  // namespace

int main(int argc, char** argv) {
  int trials = 20;
  std::string markdown, csv_file;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--trials" && i + 1 < argc) trials = std::max(1, std::atoi(argv[++i]));
    else if (a == "--markdown" && i + 1 < argc) markdown = argv[++i];
    else if (a == "--csv" && i + 1 < argc) csv_file = argv[++i];
    else {
      std::cerr << "usage: asv_bench_handeye [--trials T] [--markdown FILE] [--csv FILE]\n";
      return a == "--help" ? 0 : 2;
    }
  }
  std::ostringstream md;
  md << std::fixed;
  md << "### Accuracy (median eMc error over " << trials
     << " seeded trials; synthetic views on a hemisphere 0.4-0.6 m from the target, consecutive relative rotations 10-40 deg, "
        "Gaussian noise of the given sigma per axis on every rMe and cMo)\n\n"
     << "| eMc rotation | N | noise (deg / mm) | asv refined (deg / mm) | best peer rotation | best peer translation | asv robust | at or below both | paired: trials refined <= that peer (rot / trans) |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  std::ostringstream csv;
  csv << "emc_rotation_deg,views,noise_deg,noise_mm,method,median_rotation_deg,median_translation_mm\n";
  int cells = 0, wins = 0;
  for (double angle : {5.0, 170.0, 180.0}) {
    for (int n : {5, 10, 20, 50}) {
      for (const auto& noise : {std::pair<double, double>{0.05, 0.05}, {0.2, 0.5}, {1.0, 2.0}}) {
        std::map<std::string, std::vector<double>> er, et;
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
        }
        for (const auto& [name, v] : er) {
          csv << angle << "," << n << "," << noise.first << "," << noise.second << "," << name << "," << median(v) << ","
              << median(et[name]) << "\n";
        }
        std::string best_r_name, best_t_name;
        double best_r = INFINITY, best_t = INFINITY;
        for (const auto& [name, v] : er) {
          if (name.rfind("asv", 0) == 0) continue;
          if (median(v) < best_r) { best_r = median(v); best_r_name = name; }
          if (median(et[name]) < best_t) { best_t = median(et[name]); best_t_name = name; }
        }
        const double ar = median(er["asv refined"]), at = median(et["asv refined"]);
        const bool win = ar <= best_r && at <= best_t;
        int paired_r = 0, paired_t = 0;  // same data for every method: count the trials asv wins
        for (int t = 0; t < trials && !best_r_name.empty() && !best_t_name.empty(); ++t) {
          paired_r += er["asv refined"][static_cast<std::size_t>(t)] <= er[best_r_name][static_cast<std::size_t>(t)];
          paired_t += et["asv refined"][static_cast<std::size_t>(t)] <= et[best_t_name][static_cast<std::size_t>(t)];
        }
        ++cells;
        wins += win;
        md << "| " << std::setprecision(0) << angle << " | " << n << " | " << std::setprecision(2) << noise.first << " / " << noise.second
           << " | " << std::setprecision(4) << ar << " / " << at << " | " << best_r << " (" << best_r_name << ") | " << best_t << " ("
           << best_t_name << ") | " << median(er["asv robust"]) << " / " << median(et["asv robust"]) << " | " << (win ? "yes" : "no")
           << " | " << paired_r << " / " << paired_t << " of " << trials << " |\n";
        std::cerr << "." << std::flush;
      }
    }
  }
  md << "\nasv refined at or below the best peer in both rotation and translation: " << wins << " of " << cells << " cells.\n\n";

  const std::string dir = std::string(ASV_DATASETS_DIR) + "/visp-3.5-panda-poses/";
  try {
    const PosePairs p = readPosePairs(dir + "pose_fPe_%d.yaml", dir + "pose_cPo_%d.yaml");
    md << "### Panda recording (ViSP 3.5 tutorial data, " << p.indices.size() << " views): mean rMo residual as ViSP computes it\n\n"
       << "| method | rotation (deg) | translation (mm) |\n|---|---|---|\n";
    for (const MethodRun& r : compareHandEye(p.rMe, p.cMo, HandEyeSetup::EyeInHand, 1)) {
      md << "| " << r.name << " | " << std::setprecision(4) << r.residual_rotation_deg << " | " << r.residual_translation_mm << " |\n";
    }
    for (HandEyeNoiseModel m : {HandEyeNoiseModel::Isotropic, HandEyeNoiseModel::RotationFirst}) {
      HandEyeOptions o;
      o.noise_model = m;
      const HandEyeResult r = calibrateHandEye(p.rMe, p.cMo, HandEyeSetup::EyeInHand, o);
      md << "| asv refined, " << toString(m) << " noise model | " << std::setprecision(6) << r.residual_rotation_deg << " | "
         << std::setprecision(4) << r.residual_translation_mm << " |\n";
    }
    md << "\n";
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
  md << "### Speed at N = 20 (median of 31 solves, one thread)\n\n| method | time per solve (us) | vs OpenCV TSAI | vs ViSP |\n|---|---|---|---|\n";
  for (const MethodRun& r : runs) {
    md << "| " << r.name << " | " << std::setprecision(1) << r.time_us << " | " << std::setprecision(3) << r.time_us / t_tsai << " | "
       << std::setprecision(4) << r.time_us / t_visp << " |\n";
  }
  std::cerr << "\n";
  std::cout << md.str();
  if (!markdown.empty()) std::ofstream(markdown) << md.str();
  if (!csv_file.empty()) std::ofstream(csv_file) << csv.str();
  return 0;
}
