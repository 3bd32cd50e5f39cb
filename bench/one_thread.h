// SPDX-License-Identifier: GPL-2.0-or-later
// The benches that say "one thread" make it so: OpenCV's pool (TBB in Debian's OpenCV 4.6) off
// (cv::setNumThreads(1): its functions run sequentially), OpenMP (ViSP and Eigen are built with it)
// at one thread, Eigen at one thread, and OpenBLAS at one thread if that is the BLAS loaded. Returns
// the setting as the libraries report it, with the BLAS / LAPACK libraries actually loaded, for the
// bench to print. Call it first in main(), from the thread that runs the measurements (OpenMP's
// thread count is per calling thread).
#pragma once

#include <dlfcn.h>
#include <link.h>

#include <Eigen/Core>
#include <climits>
#include <cstdlib>
#include <opencv2/core/utility.hpp>
#include <set>
#include <string>

namespace asv::bench {

inline std::string useOneThread() {
  setenv("OMP_NUM_THREADS", "1", 1);  // for anything that reads it later (libgomp already has)
  setenv("OPENBLAS_NUM_THREADS", "1", 1);
  cv::setNumThreads(1);
  Eigen::setNbThreads(1);
  using SetThreads = void (*)(int);
  using GetThreads = int (*)();
  // Through dlsym: the bench does not link these itself, ViSP / OpenCV bring them in.
  const auto set = [](const char* name) {
    if (const auto f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, name))) f(1);
  };
  const auto get = [](const char* name) -> std::string {
    const auto f = reinterpret_cast<GetThreads>(dlsym(RTLD_DEFAULT, name));
    return f ? std::to_string(f()) : std::string();
  };
  set("omp_set_num_threads");
  set("openblas_set_num_threads");
  // OpenCV's parallel framework as its build information names it ("Parallel framework: TBB (...)").
  const std::string info = cv::getBuildInformation();
  std::string framework = "unknown framework";
  if (const std::size_t at = info.find("Parallel framework:"); at != std::string::npos) {
    const std::size_t begin = info.find_first_not_of(' ', at + 19), end = info.find_first_of("(\n", begin);
    framework = info.substr(begin, end - begin);
    framework.erase(framework.find_last_not_of(' ') + 1);
  }
  std::string out = "threads: OpenCV " + std::to_string(cv::getNumThreads()) + " (" + framework + ")";
  const std::string omp = get("omp_get_max_threads");
  out += ", OpenMP " + (omp.empty() ? std::string("not loaded") : omp);
  out += ", Eigen " + std::to_string(Eigen::nbThreads());
  const std::string openblas = get("openblas_get_num_threads");
  if (!openblas.empty()) out += ", OpenBLAS " + openblas;
  // The BLAS / LAPACK libraries loaded (resolved through Debian's alternatives symlinks).
  std::set<std::string> libs;
  dl_iterate_phdr(
      [](dl_phdr_info* phdr, std::size_t, void* data) {
        const std::string name = phdr->dlpi_name ? phdr->dlpi_name : "";
        const std::string base = name.substr(name.find_last_of('/') + 1);
        if (base.find("blas") != std::string::npos || base.find("lapack") != std::string::npos) {
          char real[PATH_MAX];
          static_cast<std::set<std::string>*>(data)->insert(realpath(name.c_str(), real) ? real : name);
        }
        return 0;
      },
      &libs);
  out += "; BLAS/LAPACK loaded:";
  if (libs.empty()) out += " none";
  for (const std::string& l : libs) out += " " + l;
  if (openblas.empty()) out += " (no OpenBLAS thread pool)";
  return out;
}

}  // namespace asv::bench
