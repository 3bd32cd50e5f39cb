// SPDX-License-Identifier: GPL-2.0-or-later
#include "calibration/compare.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "calibration/peers.h"
#include "geometry/error.h"
#include "geometry/units.h"
#include "numerics/timing.h"

namespace asv {
namespace {
void finish(MethodRun& run, const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup,
            const std::optional<Pose>& truth) {
  if (!run.ok) return;
  HandEyeResult res;
  computeVispResidual(rMe, cMo, setup, run.X, res);
  run.residual_rotation_deg = res.residual_rotation_deg;
  run.residual_translation_mm = res.residual_translation_mm;
  if (truth) {
    const PoseDistance d = distance(run.X, *truth);
    run.error_rotation_deg = d.rotation_rad * kDegPerRad;
    run.error_translation_mm = d.translation_m * 1e3;
  }
}
}  // namespace

std::vector<MethodRun> compareHandEye(const std::vector<Pose>& rMe, const std::vector<Pose>& cMo, HandEyeSetup setup,
                                      int repeat, const std::optional<Pose>& truth) {
  if (repeat < 1) throw InputError("compare: repeat must be >= 1");
  std::vector<MethodRun> out;
  for (HandEyeMethod m : {HandEyeMethod::Paper, HandEyeMethod::Robust, HandEyeMethod::Refined}) {
    MethodRun run;
    run.name = std::string("asv ") + toString(m);
    HandEyeOptions o;
    o.method = m;
    try {
      HandEyeResult r;
      run.time_us = 1e6 * medianSeconds(repeat, [&](int) { r = calibrateHandEye(rMe, cMo, setup, o); });
      run.X = r.X;
      run.ok = true;
    } catch (const Error& e) {
      run.note = e.what();
    }
    finish(run, rMe, cMo, setup, truth);
    out.push_back(run);
  }
  for (peers::Peer p : peers::allPeers()) {
    MethodRun run;
    run.name = peers::toString(p);
    peers::PeerResult r;
    run.time_us = 1e6 * medianSeconds(repeat, [&](int) { r = peers::solve(p, rMe, cMo, setup); });
    run.ok = r.ok;
    run.note = r.note;
    run.X = r.X;
    finish(run, rMe, cMo, setup, truth);
    out.push_back(run);
  }
  return out;
}

}  // namespace asv
