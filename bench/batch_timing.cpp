// SPDX-License-Identifier: GPL-2.0-or-later
// The C++ reference for bench/python_bench.py: reconstructBatch on pixel pairs read from a file of
// N x 4 float64 rows (u1, v1, u2, v2), in structure-of-arrays buffers, best of R runs.
// Usage: asv_bench_batch RIG.yaml PIXELS.f64 [--method M] [--threads T] [--repeat R]
// Prints one JSON object: {"points", "method", "threads", "repeat", "best_ms"}.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "geometry/error.h"
#include "stereo/batch.h"
#include "stereo/rig_io.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: asv_bench_batch RIG.yaml PIXELS.f64 [--method M] [--threads T] [--repeat R]\n";
    return 2;
  }
  try {
    std::string method = "auto";
    unsigned threads = 1;
    int repeat = 5;
    for (int i = 3; i + 1 < argc; i += 2) {
      const std::string a = argv[i], v = argv[i + 1];
      if (a == "--method") method = v;
      else if (a == "--threads") threads = static_cast<unsigned>(std::stoul(v));
      else if (a == "--repeat") repeat = std::stoi(v);
      else throw asv::InputError("unknown option " + a);
    }
    const asv::RigFile rig = asv::loadRig(argv[1]);
    std::ifstream f(argv[2], std::ios::binary | std::ios::ate);
    if (!f) throw asv::InputError(std::string(argv[2]) + ": cannot read");
    const auto bytes = static_cast<std::size_t>(f.tellg());
    if (bytes == 0 || bytes % (4 * sizeof(double)) != 0) throw asv::InputError(std::string(argv[2]) + ": not N x 4 float64 values");
    const std::size_t n = bytes / (4 * sizeof(double));
    std::vector<double> rows(4 * n);
    f.seekg(0);
    f.read(reinterpret_cast<char*>(rows.data()), static_cast<std::streamsize>(bytes));
    std::vector<double> u1(n), v1(n), u2(n), v2(n), x(n), y(n), z(n), cond(n);
    std::vector<std::uint8_t> status(n);
    for (std::size_t i = 0; i < n; ++i) {
      u1[i] = rows[4 * i];
      v1[i] = rows[4 * i + 1];
      u2[i] = rows[4 * i + 2];
      v2[i] = rows[4 * i + 3];
    }
    asv::BatchOptions o;
    o.stereo.method = asv::parseStereoMethod(method);
    o.threads = threads;
    double best = 1e300;
    for (int r = 0; r < std::max(1, repeat); ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      asv::reconstructBatch(rig.rig, {u1.data(), v1.data(), u2.data(), v2.data(), n, 1},
                            {x.data(), y.data(), z.data(), status.data(), cond.data(), 1}, o);
      best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    std::printf("{\"points\": %zu, \"method\": \"%s\", \"threads\": %u, \"repeat\": %d, \"best_ms\": %.6f}\n", n, method.c_str(), threads,
                repeat, best);
    return 0;
  } catch (const asv::InputError& e) {
    std::cerr << "asv_bench_batch: " << e.what() << "\n";
    return 2;
  }
}
