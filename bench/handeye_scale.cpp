// SPDX-License-Identifier: GPL-2.0-or-later
// Hand-eye calibration at scale (issue 20, section 4): time and peak memory of one solve against
// the number of views N, asv beside ViSP and OpenCV in the same run, on one thread. Each (method, N)
// runs in a child process of its own, so that its peak resident memory (getrusage of the child) is
// its own; the data set (synthetic, 0.2 deg / 0.5 mm) is made in the child before the solve, and its
// resident size then is reported as the baseline. A method is skipped at an N where its time,
// extrapolated from the previous N (quadratic for the peers, whose linear step uses every pair;
// linear for asv), would exceed the budget (default 60 s), and a child still running at twice the
// budget is killed.
// Usage: asv_bench_handeye_scale [--views 100,1000,10000,50000] [--budget-s 60] [--markdown FILE]
//        asv_bench_handeye_scale --write-poses DIR --views N   (ViSP pose files for asv handeye)
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "calibration/dataset_io.h"
#include "calibration/hand_eye.h"
#include "calibration/peers.h"
#include "calibration/synthetic.h"
#include "geometry/units.h"
#include "one_thread.h"

using namespace asv;

namespace {
struct Measure {
  bool ok = false;
  std::string note;
  double seconds = 0.0, peak_mb = 0.0, baseline_mb = 0.0, error_deg = 0.0, error_mm = 0.0;
};

double maxRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

SyntheticHandEye data(int n) {
  SyntheticHandEyeOptions o = defaultSyntheticOptions();
  o.views = n;
  o.rotation_noise_deg = 0.2;
  o.translation_noise_mm = 0.5;
  o.seed = 7;
  return makeSyntheticHandEye(o);
}

/// In the child: make the data, solve once, write "seconds baseline_mb error_deg error_mm" to fd.
[[noreturn]] void child(const std::string& method, int n, int fd) {
  const SyntheticHandEye d = data(n);
  const double baseline = maxRssMb();
  Pose X;
  bool ok = true;
  std::string note;
  const auto t0 = std::chrono::steady_clock::now();
  if (method == "asv refined") {
    X = calibrateHandEye(d.rMe, d.cMo, HandEyeSetup::EyeInHand).X;
  } else {
    for (peers::Peer p : peers::allPeers()) {
      if (method != peers::toString(p)) continue;
      const peers::PeerResult r = peers::solve(p, d.rMe, d.cMo, HandEyeSetup::EyeInHand);
      X = r.X;
      ok = r.ok;
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const PoseDistance e = distance(X, d.eMc);
  char line[256];
  const int len = std::snprintf(line, sizeof line, "%d %.6f %.3f %.6g %.6g\n", ok ? 1 : 0, s, baseline, e.rotation_rad * kDegPerRad,
                                e.translation_m * 1e3);
  if (len > 0 && write(fd, line, static_cast<std::size_t>(len)) != len) _exit(3);
  _exit(0);
}

Measure run(const std::string& method, int n, double budget_s) {
  int fds[2];
  if (pipe(fds) != 0) return {false, "pipe failed"};
  const pid_t pid = fork();
  if (pid < 0) return {false, "fork failed"};
  if (pid == 0) {
    close(fds[0]);
    child(method, n, fds[1]);
  }
  close(fds[1]);
  Measure m;
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  rusage u{};
  for (;;) {
    const pid_t w = wait4(pid, &status, WNOHANG, &u);
    if (w == pid) break;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > 2.0 * budget_s) {
      kill(pid, SIGKILL);
      wait4(pid, &status, 0, &u);
      close(fds[0]);
      m.note = "killed after " + std::to_string(static_cast<int>(2 * budget_s)) + " s";
      return m;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  char buf[256] = {};
  const ssize_t got = read(fds[0], buf, sizeof buf - 1);
  close(fds[0]);
  int ok = 0;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || got <= 0 ||
      std::sscanf(buf, "%d %lf %lf %lf %lf", &ok, &m.seconds, &m.baseline_mb, &m.error_deg, &m.error_mm) != 5) {
    m.note = "the child failed";
    return m;
  }
  m.ok = ok == 1;
  if (!m.ok) m.note = "the solver reported failure";
  m.peak_mb = static_cast<double>(u.ru_maxrss) / 1024.0;
  return m;
}

std::vector<int> parseViews(const std::string& s) {
  std::vector<int> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(std::stoi(item));
  return v;
}
}  // namespace

int main(int argc, char** argv) {
  std::vector<int> views{100, 1000, 10000, 50000};
  double budget_s = 60.0;
  std::string markdown, write_dir;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--views" && i + 1 < argc) views = parseViews(argv[++i]);
    else if (a == "--budget-s" && i + 1 < argc) budget_s = std::stod(argv[++i]);
    else if (a == "--markdown" && i + 1 < argc) markdown = argv[++i];
    else if (a == "--write-poses" && i + 1 < argc) write_dir = argv[++i];
    else {
      std::cerr << "usage: asv_bench_handeye_scale [--views N1,N2,...] [--budget-s S] [--markdown FILE]\n"
                   "       asv_bench_handeye_scale --write-poses DIR --views N\n";
      return a == "--help" ? 0 : 2;
    }
  }
  if (!write_dir.empty()) {
    const SyntheticHandEye d = data(views.front());
    for (std::size_t i = 0; i < d.rMe.size(); ++i) {
      writeVispPoseYaml(write_dir + "/pose_fPe_" + std::to_string(i + 1) + ".yaml", d.rMe[i]);
      writeVispPoseYaml(write_dir + "/pose_cPo_" + std::to_string(i + 1) + ".yaml", d.cMo[i]);
    }
    std::cout << "wrote " << 2 * d.rMe.size() << " pose files into " << write_dir << "\n";
    return 0;
  }
  const std::string threads = bench::useOneThread();
  const std::vector<std::string> methods{"asv refined", "ViSP calibrate", "OpenCV TSAI", "OpenCV PARK", "OpenCV DANIILIDIS", "OpenCV RWHE SHAH"};
  std::map<std::string, std::pair<int, double>> last;  // method -> (N, seconds) of its previous run
  std::ostringstream md;
  md << "Hand-eye at scale: one solve of N synthetic views (0.2 deg / 0.5 mm), each in a child process; " << threads
     << ". Peak = the child's peak resident memory, data = its resident memory once the views exist.\n\n"
     << "| N | method | time (s) | peak memory (MB) | of which data (MB) | eMc error (deg / mm) |\n|---|---|---|---|---|---|\n";
  for (int n : views) {
    for (const std::string& m : methods) {
      const auto it = last.find(m);
      if (it != last.end()) {
        const double ratio = static_cast<double>(n) / it->second.first;
        const double predicted = it->second.second * (m == "asv refined" ? ratio : ratio * ratio);
        if (predicted > budget_s) {
          md << "| " << n << " | " << m << " | skipped: about " << std::fixed << std::setprecision(0) << predicted
             << " s extrapolated | | | |\n";
          std::cerr << n << " " << m << ": skipped (" << predicted << " s extrapolated)\n";
          last[m] = {n, predicted};
          continue;
        }
      }
      const Measure r = run(m, n, budget_s);
      std::cerr << n << " " << m << ": " << (r.ok ? "" : r.note + " ") << r.seconds << " s, " << r.peak_mb << " MB\n";
      if (!r.ok && r.seconds == 0.0) {
        md << "| " << n << " | " << m << " | " << r.note << " | | | |\n";
        last[m] = {n, 2.0 * budget_s};
        continue;
      }
      md << "| " << n << " | " << m << " | " << std::fixed << std::setprecision(3) << r.seconds << " | " << std::setprecision(0) << r.peak_mb
         << " | " << r.baseline_mb << " | " << std::setprecision(4) << r.error_deg << " / " << r.error_mm << (r.ok ? "" : " (" + r.note + ")")
         << " |\n";
      last[m] = {n, r.seconds};
    }
  }
  std::cout << md.str();
  if (!markdown.empty()) {
    std::ofstream f(markdown);
    f << md.str();
  }
  return 0;
}
