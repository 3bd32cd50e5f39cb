// SPDX-License-Identifier: GPL-2.0-or-later
// Batch stereo reconstruction, side by side in one process: asv's methods against
// cv::triangulatePoints and a plain memory stream of the same bytes (4 doubles in, 3 out per
// point). Reports throughput as ratios and the relative 3D error distribution at a given pixel
// noise. Every timed method is the best of R runs (the memory stream: of R before and R after the
// kernels); OpenCV's and the libraries' own thread pools are set to one thread (the setting is
// printed), asv's "2 threads" rows run their own second std::thread.
// Usage: asv_bench_stereo [--points N] [--repeat R] [--noise-px S] [--seed K] [--error-seeds LIST] [--markdown FILE] [--csv FILE]
//   --error-seeds: comma-separated seeds (default 1,2,3,7; "" for none) on which auto's error tail is
//     compared with cv::triangulatePoints' (errors only, nothing timed)
//   --csv: the tail of each method's error distribution (exceedance probability, relative error),
//   the data of bench/run.sh's plot
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <opencv2/calib3d.hpp>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include "one_thread.h"
#include "paper/reference_setup.h"
#include "stereo/batch.h"

using namespace asv;
using Clock = std::chrono::steady_clock;

namespace {

struct Data {
  std::vector<double> u1, v1, u2, v2;       // noisy distorted pixels
  std::vector<double> X, Y, Z;              // truth in C1
};

/// Points in the paper's scene volume (docs/math.md §6: z_c1 ~ 0.3-0.55 m) in front of both cameras.
Data makeData(const StereoRig& rig, std::size_t n, double noise_px, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uu(0.0, 1.0), depth(0.30, 0.55);
  std::normal_distribution<double> noise(0.0, noise_px);
  Data d;
  for (auto* v : {&d.u1, &d.v1, &d.u2, &d.v2, &d.X, &d.Y, &d.Z}) v->reserve(n);
  while (d.u1.size() < n) {
    const Eigen::Vector2d px(uu(rng) * rig.camera1().width(), uu(rng) * rig.camera1().height());
    const Eigen::Vector2d ray = rig.camera1().undistortToNormalized(px);
    const double z = depth(rng);
    const Eigen::Vector3d P(ray.x() * z, ray.y() * z, z);
    Eigen::Vector2d uv1, uv2;
    if (!rig.camera1().project(P, uv1) || !rig.camera2().project(rig.c2Mc1().act(P), uv2)) continue;
    if (uv2.x() < 0 || uv2.y() < 0 || uv2.x() > rig.camera2().width() || uv2.y() > rig.camera2().height()) continue;
    d.u1.push_back(uv1.x() + noise(rng));
    d.v1.push_back(uv1.y() + noise(rng));
    d.u2.push_back(uv2.x() + noise(rng));
    d.v2.push_back(uv2.y() + noise(rng));
    d.X.push_back(P.x());
    d.Y.push_back(P.y());
    d.Z.push_back(P.z());
  }
  return d;
}

template <typename F>
double bestSeconds(int repeat, F&& f) {
  double best = 1e300;
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return best;
}

// Cloned like the batch kernels so that the bound uses the same vector width.
__attribute__((noinline, target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void memoryStream(const Data& d, double* __restrict x, double* __restrict y, double* __restrict z, std::size_t n) {
  const double* __restrict a = d.u1.data();
  const double* __restrict b = d.v1.data();
  const double* __restrict c = d.u2.data();
  const double* __restrict e = d.v2.data();
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = a[i] + e[i];
    y[i] = b[i] + e[i];
    z[i] = c[i] + e[i];
  }
}

struct ErrorStats {
  double p50 = 0, p99 = 0, p9999 = 0, max = 0;
  std::size_t not_finite = 0;
  std::vector<std::pair<double, double>> tail;  // (P(error > e), e), 1/2 down to 1/n
};

ErrorStats stats(const Data& d, const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z) {
  std::vector<double> e(d.X.size());
  ErrorStats s;
  for (std::size_t i = 0; i < e.size(); ++i) {
    const double dx = x[i] - d.X[i], dy = y[i] - d.Y[i], dz = z[i] - d.Z[i];
    e[i] = std::sqrt(dx * dx + dy * dy + dz * dz) / std::sqrt(d.X[i] * d.X[i] + d.Y[i] * d.Y[i] + d.Z[i] * d.Z[i]);
    if (!std::isfinite(e[i])) {
      e[i] = std::numeric_limits<double>::infinity();
      ++s.not_finite;
    }
  }
  std::sort(e.begin(), e.end());
  const auto q = [&](double p) { return e[std::min(e.size() - 1, static_cast<std::size_t>(p * (e.size() - 1) + 0.5))]; };
  s.p50 = q(0.5);
  s.p99 = q(0.99);
  s.p9999 = q(0.9999);
  s.max = e.back();
  const double n = static_cast<double>(e.size());
  for (double k = 0; k <= 60; ++k) {  // 60 points log-spaced in the exceedance probability
    const double exceed = std::pow(0.5, 1.0 + k * (std::log2(n) - 1.0) / 60.0);
    s.tail.emplace_back(exceed, q(1.0 - exceed));
  }
  return s;
}

/// cv::triangulatePoints on undistorted pixels (OpenCV has no model of the paper's k); the best time
/// of `repeat` runs, the points (dehomogenised) in x, y, z.
double triangulateCv(const StereoRig& rig, const Data& noisy, std::vector<double>& x, std::vector<double>& y, std::vector<double>& z,
                     int repeat) {
  const std::size_t n = noisy.u1.size();
  const auto K = [](const CameraModel& c) -> cv::Mat {
    return cv::Mat((cv::Mat_<double>(3, 3) << c.fx(), 0, c.u0(), 0, c.fy(), c.v0(), 0, 0, 1));
  };
  const Eigen::Matrix3d R = rig.c2Mc1().rotation();
  const Eigen::Vector3d t = rig.c2Mc1().t;
  const cv::Mat Rt = cv::Mat((cv::Mat_<double>(3, 4) << R(0, 0), R(0, 1), R(0, 2), t.x(), R(1, 0), R(1, 1), R(1, 2), t.y(),
                              R(2, 0), R(2, 1), R(2, 2), t.z()));
  const cv::Mat P1 = K(rig.camera1()) * cv::Mat::eye(3, 4, CV_64F), P2 = K(rig.camera2()) * Rt;
  cv::Mat x1(2, static_cast<int>(n), CV_64F), x2(2, static_cast<int>(n), CV_64F), X;
  for (std::size_t i = 0; i < n; ++i) {
    const auto und = [](const CameraModel& c, double u, double v) {
      const Eigen::Vector2d m = c.undistortToNormalized({u, v});
      return Eigen::Vector2d(c.u0() + c.fx() * m.x(), c.v0() + c.fy() * m.y());
    };
    const Eigen::Vector2d a = und(rig.camera1(), noisy.u1[i], noisy.v1[i]), b = und(rig.camera2(), noisy.u2[i], noisy.v2[i]);
    const int c = static_cast<int>(i);
    x1.at<double>(0, c) = a.x(); x1.at<double>(1, c) = a.y();
    x2.at<double>(0, c) = b.x(); x2.at<double>(1, c) = b.y();
  }
  const double seconds = bestSeconds(repeat, [&] { cv::triangulatePoints(P1, P2, x1, x2, X); });
  for (std::size_t i = 0; i < n; ++i) {
    const int c = static_cast<int>(i);
    const double w = X.at<double>(3, c);
    x[i] = X.at<double>(0, c) / w;
    y[i] = X.at<double>(1, c) / w;
    z[i] = X.at<double>(2, c) / w;
  }
  return seconds;
}

std::string cpuModel() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown";
}

}  // namespace

int main(int argc, char** argv) {
  const std::string library_threads = bench::useOneThread();
  std::size_t n = 1000000;
  std::uint64_t seed = 7;
  int repeat = 5;
  double noise_px = 0.1;
  std::vector<std::uint64_t> error_seeds{1, 2, 3, 7};
  std::string markdown, csv_file;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "missing value after " << a << "\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--points") n = std::stoul(next());
    else if (a == "--repeat") repeat = std::stoi(next());
    else if (a == "--noise-px") noise_px = std::stod(next());
    else if (a == "--markdown") markdown = next();
    else if (a == "--csv") csv_file = next();
    else if (a == "--seed") seed = std::stoull(next());
    else if (a == "--error-seeds") {
      error_seeds.clear();
      std::istringstream list(next());
      for (std::string item; std::getline(list, item, ',');) {
        if (!item.empty()) error_seeds.push_back(std::stoull(item));
      }
    } else {
      std::cerr << "usage: asv_bench_stereo [--points N] [--repeat R] [--noise-px S] [--seed K] [--error-seeds LIST] [--markdown FILE] [--csv FILE]\n";
      return a == "--help" ? 0 : 2;
    }
  }
  if (n < 1000 || repeat < 1 || !(noise_px >= 0)) {
    std::cerr << "asv_bench_stereo: need --points >= 1000, --repeat >= 1, --noise-px >= 0\n";
    return 2;
  }

  const paper::ReferenceSetup setup = paper::loadReferenceSetup(std::string(ASV_SOURCE_DIR) + "/config/paper/reference.yaml");
  const StereoRig rig = setup.rig();
  const Data exact = makeData(rig, n, 0.0, seed);
  const Data noisy = makeData(rig, n, noise_px, seed);

  std::vector<double> x(n), y(n), z(n);
  struct Row {
    std::string name;
    double seconds;
    ErrorStats err;
    bool has_err;
  };
  std::vector<Row> rows;

  const auto stream = [&] { memoryStream(exact, x.data(), y.data(), z.data(), n); };
  double t_stream = bestSeconds(repeat, stream);
  rows.push_back({"memory stream (bound)", t_stream, {}, false});

  for (StereoMethod m : {StereoMethod::Paper, StereoMethod::Lsq, StereoMethod::Optimal, StereoMethod::Auto}) {
    for (unsigned threads : {1u, 2u}) {
      BatchOptions opt;
      opt.stereo.method = m;
      opt.threads = threads;
      const PixelPairsView in{exact.u1.data(), exact.v1.data(), exact.u2.data(), exact.v2.data(), n};
      const PointsView out{x.data(), y.data(), z.data()};
      const double t = bestSeconds(repeat, [&] { reconstructBatch(rig, in, out, opt); });
      const PixelPairsView in_noisy{noisy.u1.data(), noisy.v1.data(), noisy.u2.data(), noisy.v2.data(), n};
      reconstructBatch(rig, in_noisy, out, opt);
      rows.push_back({std::string("asv ") + toString(m) + (threads == 2 ? " (2 threads)" : ""), t, stats(noisy, x, y, z), true});
    }
  }

  // The same cameras with real-lens models (Brown-Conrady, a Bumblebee2-like k1 = -0.36, k2 = 0.18
  // and tangential terms): the pixels are undistorted iteratively before the same kernel.
  {
    const auto withLens = [](const CameraModel& c) {
      Eigen::VectorXd d(5);
      d << -0.36, 0.18, 1e-3, -5e-4, 0.0;
      return CameraModel(c.fx(), c.mu(), c.u0(), c.v0(), LensDistortion(DistortionModel::BrownConrady, d), c.width(), c.height());
    };
    const StereoRig lens_rig(withLens(rig.camera1()), withLens(rig.camera2()), rig.c2Mc1());
    const Data lens_exact = makeData(lens_rig, n, 0.0, seed), lens_noisy = makeData(lens_rig, n, noise_px, seed);
    for (unsigned threads : {1u, 2u}) {
      BatchOptions opt;
      opt.threads = threads;
      const PixelPairsView in{lens_exact.u1.data(), lens_exact.v1.data(), lens_exact.u2.data(), lens_exact.v2.data(), n};
      const PointsView out{x.data(), y.data(), z.data()};
      const double t = bestSeconds(repeat, [&] { reconstructBatch(lens_rig, in, out, opt); });
      const PixelPairsView in_noisy{lens_noisy.u1.data(), lens_noisy.v1.data(), lens_noisy.u2.data(), lens_noisy.v2.data(), n};
      reconstructBatch(lens_rig, in_noisy, out, opt);
      rows.push_back({std::string("asv auto, Brown-Conrady lenses") + (threads == 2 ? " (2 threads)" : ""), t, stats(lens_noisy, x, y, z), true});
    }
  }

  // The lens path's cost against the paper-k path's (issue 32 asks for at most 2x).
  double lens_ratio = NAN;
  {
    const auto rate = [&](const std::string& name) {
      for (const Row& r : rows) {
        if (r.name == name) return static_cast<double>(n) / r.seconds;
      }
      return static_cast<double>(NAN);
    };
    lens_ratio = rate("asv auto") / rate("asv auto, Brown-Conrady lenses");
  }

  // cv::triangulatePoints on undistorted pixels (OpenCV has no model of the paper's k), best of
  // `repeat` runs like every other row.
  const double t_cv = triangulateCv(rig, noisy, x, y, z, repeat);
  rows.push_back({"cv::triangulatePoints", t_cv, stats(noisy, x, y, z), true});
  // The bound again at the end (clock ramp-up, page faults): the best of both passes.
  t_stream = std::min(t_stream, bestSeconds(repeat, stream));
  rows.front().seconds = t_stream;

  std::ostringstream md;
  md << std::setprecision(3);
  md << "| method | points/s | vs memory stream | vs cv::triangulatePoints | rel. error p50 | p99 | p99.99 | max | non-finite |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    const double rate = n / r.seconds;
    md << "| " << r.name << " | " << std::scientific << rate << " | " << std::fixed << std::setprecision(3)
       << t_stream / r.seconds << " | " << std::setprecision(1) << t_cv / r.seconds << "x | " << std::scientific
       << std::setprecision(2);
    if (r.has_err) {
      md << r.err.p50 << " | " << r.err.p99 << " | " << r.err.p9999 << " | " << r.err.max << " | " << r.err.not_finite << " |\n";
    } else {
      md << "- | - | - | - | - |\n";
    }
    md << std::setprecision(3);
  }
  std::ostringstream head;
  head << "Machine: " << cpuModel() << ", " << std::thread::hardware_concurrency() << " hardware threads. "
       << n << " points in the paper's scene (docs/math.md §6 rig, z_c1 0.30-0.55 m), every method best of " << repeat
       << " runs (the memory stream: of " << repeat << " before and " << repeat << " after the kernels), seed " << seed << "; errors at "
       << noise_px << " px Gaussian noise in both images, relative to |P|. Library " << library_threads << ".\n\n";
  const auto find = [&](const std::string& name) -> const Row& {
    return *std::find_if(rows.begin(), rows.end(), [&](const Row& r) { return r.name == name; });
  };
  const Row& paper_row = find("asv paper");
  const Row& auto_row = find("asv auto");
  const Row& auto2_row = find("asv auto (2 threads)");
  const Row& cv_row = rows.back();
  std::ostringstream checks;
  checks << std::setprecision(4) << "\nTargets (issue 2):\n\n"
         << "| target | measured | met |\n|---|---|---|\n"
         << "| paper kernel >= 80% of the memory stream (1 thread) | " << 100.0 * t_stream / paper_row.seconds << "% | "
         << (t_stream / paper_row.seconds >= 0.8 ? "yes" : "no") << " |\n"
         << "| auto >= 100x cv::triangulatePoints (1 thread) | " << t_cv / auto_row.seconds << "x | "
         << (t_cv / auto_row.seconds >= 100 ? "yes" : "no") << " |\n"
         << "| auto >= 100x cv::triangulatePoints (2 threads) | " << t_cv / auto2_row.seconds << "x | "
         << (t_cv / auto2_row.seconds >= 100 ? "yes" : "no") << " |\n"
         << "| auto with Brown-Conrady lenses <= 2x the time with the paper's k (1 thread, issue 32) | " << lens_ratio << "x | "
         << (lens_ratio <= 2.0 ? "yes" : "no") << " |\n"
         << std::scientific << "| auto p99.99 rel. error <= cv's | " << auto_row.err.p9999 << " vs " << cv_row.err.p9999
         << " | " << (auto_row.err.p9999 <= cv_row.err.p9999 ? "yes" : "no") << " |\n"
         << "| auto max rel. error <= cv's | " << auto_row.err.max << " vs " << cv_row.err.max << " | "
         << (auto_row.err.max <= cv_row.err.max ? "yes" : "no") << " |\n"
         << "| eq 21 alone (paper) max rel. error | " << paper_row.err.max << " (" << std::fixed << std::setprecision(0)
         << paper_row.err.max / cv_row.err.max << "x cv's) | - |\n";
  // Each method's error quantiles against cv::triangulatePoints', in percent (method / cv - 1).
  checks << "\nError quantiles against cv::triangulatePoints (method / cv - 1, seed " << seed << "):\n\n"
         << "| method | p50 | p99 | p99.99 | max |\n|---|---|---|---|---|\n" << std::fixed;
  for (const Row& r : rows) {
    // The lens rows solve other pixels (the same points through other lenses): not cv's data.
    if (!r.has_err || &r == &cv_row || r.name.find("threads") != std::string::npos || r.name.find("lenses") != std::string::npos) continue;
    const auto gap = [](double a, double b) {
      std::ostringstream g;
      g << std::fixed << std::showpos << std::setprecision(std::fabs(a / b - 1) < 0.1 ? 3 : 0) << 100.0 * (a / b - 1) << "%";
      return g.str();
    };
    checks << "| " << r.name << " | " << gap(r.err.p50, cv_row.err.p50) << " | " << gap(r.err.p99, cv_row.err.p99) << " | "
           << gap(r.err.p9999, cv_row.err.p9999) << " | " << gap(r.err.max, cv_row.err.max) << " |\n";
  }
  if (!error_seeds.empty()) {
    // auto against cv::triangulatePoints on other data sets: errors only.
    checks << "\nauto against cv::triangulatePoints on other seeds (errors only, same scene and noise):\n\n"
           << "| seed | auto p99.99 | cv p99.99 | auto / cv - 1 | auto max | cv max | auto / cv - 1 |\n|---|---|---|---|---|---|---|\n";
    int p_ok = 0, max_ok = 0;
    double largest_gap = 0;
    for (std::uint64_t s : error_seeds) {
      const Data d = makeData(rig, n, noise_px, s);
      BatchOptions opt;
      opt.stereo.method = StereoMethod::Auto;
      reconstructBatch(rig, PixelPairsView{d.u1.data(), d.v1.data(), d.u2.data(), d.v2.data(), n}, PointsView{x.data(), y.data(), z.data()}, opt);
      const ErrorStats a = stats(d, x, y, z);
      triangulateCv(rig, d, x, y, z, 1);
      const ErrorStats c = stats(d, x, y, z);
      p_ok += a.p9999 <= c.p9999;
      max_ok += a.max <= c.max;
      largest_gap = std::max({largest_gap, a.p9999 / c.p9999 - 1, a.max / c.max - 1});
      checks << "| " << s << " | " << std::scientific << std::setprecision(4) << a.p9999 << " | " << c.p9999 << " | " << std::fixed
             << std::showpos << std::setprecision(4) << 100.0 * (a.p9999 / c.p9999 - 1) << "% | " << std::noshowpos << std::scientific
             << std::setprecision(4) << a.max << " | " << c.max << " | " << std::fixed << std::showpos << std::setprecision(4)
             << 100.0 * (a.max / c.max - 1) << "% |\n" << std::noshowpos;
    }
    checks << "\nauto at or below cv: p99.99 on " << p_ok << " of " << error_seeds.size() << " seeds, max on " << max_ok << " of "
           << error_seeds.size() << "; auto's largest excess over cv: " << std::setprecision(3) << 100.0 * largest_gap << "%.\n";
  }
  md << checks.str();
  std::cout << head.str() << md.str();
  if (!csv_file.empty()) {
    std::ofstream f(csv_file);
    f << "method,exceedance_probability,relative_error\n" << std::setprecision(6);
    for (const Row& r : rows) {
      if (!r.has_err || r.name.find("threads") != std::string::npos) continue;
      for (const auto& [p, e] : r.err.tail) f << r.name << "," << p << "," << e << "\n";
    }
  }
  if (!markdown.empty()) {
    std::ofstream f(markdown);
    f << head.str() << md.str();
  }
  return 0;
}
