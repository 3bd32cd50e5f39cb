// SPDX-License-Identifier: GPL-2.0-or-later
#include "paper/sensitivity.h"

#include <algorithm>
#include <cmath>

#include "geometry/error.h"
#include "paper/pipeline.h"
#include "geometry/units.h"

namespace asv::paper {
namespace {

Quaternion addToEuler(const Quaternion& q, double delta_rad) {
  EulerXYZ e = q.toEulerXYZ();
  e.alpha += delta_rad;
  e.beta += delta_rad;
  e.gamma += delta_rad;
  return Quaternion::fromEulerXYZ(e);
}

CameraModel addFocal(const CameraModel& c, double delta) {
  const double fx = c.fx() + delta, fy = c.fy() + delta;
  return CameraModel(fx, fy / fx, c.u0(), c.v0(), c.k(), c.width(), c.height());
}
}  // namespace

const char* toString(Sweep s) {
  switch (s) {
    case Sweep::HandEyeRotation: return "hand_eye_rotation";
    case Sweep::FocalLength: return "focal_length";
    case Sweep::InterCameraRotation: return "inter_camera_rotation";
  }
  return "?";
}

ErrorStats errorStats(const ReconstructionReport& r) {
  std::vector<double> e;
  double sum2 = 0;
  for (const auto& p : r.points) {
    const double v = p.error_r.norm() * 1e3;
    e.push_back(std::isfinite(v) ? v : INFINITY);
    sum2 += v * v;
  }
  std::sort(e.begin(), e.end());
  ErrorStats s;
  if (e.empty()) return s;
  s.max_mm = e.back();
  s.rms_mm = std::sqrt(sum2 / static_cast<double>(e.size()));
  s.median_mm = e.size() % 2 ? e[e.size() / 2] : 0.5 * (e[e.size() / 2 - 1] + e[e.size() / 2]);
  return s;
}

std::vector<double> referenceDeltas(Sweep s) {
  std::vector<double> d;
  if (s == Sweep::FocalLength) {
    for (int i = -4; i <= 4; ++i) d.push_back(2.5 * i);
  } else {
    for (int i = -5; i <= 5; ++i) d.push_back(0.2 * i);
  }
  return d;
}

void perturbed(const ReferenceSetup& truth, Sweep s, double delta, StereoRig& rig, Pose& eMc1) {
  eMc1 = truth.eMc1;
  CameraModel c1 = truth.camera1, c2 = truth.camera2;
  Pose c2Mc1 = truth.c2Mc1();
  switch (s) {
    case Sweep::HandEyeRotation:
      // eq 18's A_C2C1 does not depend on X1: only the mapping into {R} changes.
      eMc1 = Pose(addToEuler(truth.eMc1.q, delta * kRadPerDeg), truth.eMc1.t);
      break;
    case Sweep::FocalLength:
      c1 = addFocal(truth.camera1, delta);
      c2 = addFocal(truth.camera2, delta);
      break;
    case Sweep::InterCameraRotation:
      c2Mc1 = Pose(addToEuler(c2Mc1.q, delta * kRadPerDeg), c2Mc1.t);
      break;
  }
  rig = StereoRig(c1, c2, c2Mc1);
}

std::vector<SweepStep> runSweep(const ReferenceSetup& truth, Sweep s, const std::vector<double>& deltas) {
  std::vector<SweepStep> out;
  for (double d : deltas) {
    if (!std::isfinite(d)) throw InputError("sensitivity: deltas must be finite");
    StereoRig rig = truth.rig();
    Pose eMc1;
    perturbed(truth, s, d, rig, eMc1);
    SweepStep step{d, {}, {}};
    step.paper = errorStats(reconstructHemisphere(truth, rig, eMc1, {StereoMethod::Paper}));
    step.robust = errorStats(reconstructHemisphere(truth, rig, eMc1, {StereoMethod::Lsq}));
    out.push_back(step);
  }
  return out;
}

std::vector<LatitudeSample> latitudeCircle(const ReferenceSetup& truth, double latitude_deg, double delta_deg) {
  StereoRig rig = truth.rig();
  Pose eMc1;
  perturbed(truth, Sweep::InterCameraRotation, delta_deg, rig, eMc1);
  const ReconstructionReport exact = reconstructHemisphere(truth, truth.rig(), truth.eMc1, {StereoMethod::Paper});
  const ReconstructionReport wrong = reconstructHemisphere(truth, rig, eMc1, {StereoMethod::Paper});
  std::vector<LatitudeSample> out;
  const double r = truth.hemisphere_radius_m;
  for (std::size_t i = 0; i < exact.points.size(); ++i) {
    const Eigen::Vector3d& P = exact.points[i].P_w;
    const double lat = std::asin(std::clamp(P.z() / r, -1.0, 1.0)) * kDegPerRad;
    if (std::abs(lat - latitude_deg) > 1e-6 || std::abs(lat) > 89.999) continue;
    double lon = std::atan2(P.y(), P.x()) * kDegPerRad;
    if (lon < 0) lon += 360.0;
    const auto& e = exact.points[i].stereo;
    const auto& w = wrong.points[i].stereo;
    out.push_back({lon, e.a, e.b - e.c, w.a, w.b - w.c, exact.points[i].error_r.norm() * 1e3, wrong.points[i].error_r.norm() * 1e3});
  }
  std::sort(out.begin(), out.end(), [](const LatitudeSample& a, const LatitudeSample& b) { return a.longitude_deg < b.longitude_deg; });
  return out;
}

PointStudy pointStudy(const ReferenceSetup& truth, const std::vector<double>& deltas_deg) {
  if (deltas_deg.size() < 2) throw InputError("sensitivity: point study needs at least 2 deltas");
  std::vector<ReconstructionReport> paper_runs, robust_runs;
  for (double d : deltas_deg) {
    StereoRig rig = truth.rig();
    Pose eMc1;
    perturbed(truth, Sweep::InterCameraRotation, d, rig, eMc1);
    paper_runs.push_back(reconstructHemisphere(truth, rig, eMc1, {StereoMethod::Paper}));
    robust_runs.push_back(reconstructHemisphere(truth, rig, eMc1, {StereoMethod::Lsq}));
  }
  PointStudy study;
  const std::size_t n = paper_runs.front().points.size();
  bool found = false;
  for (std::size_t i = 0; i < n && !found; ++i) {
    for (std::size_t k = 1; k < deltas_deg.size(); ++k) {
      const auto& a = paper_runs[k - 1].points[i].stereo;
      const auto& b = paper_runs[k].points[i].stereo;
      if ((a.b - a.c) * (b.b - b.c) < 0.0 && std::abs(deltas_deg[k]) > 1e-9) {
        study.point_index = i;
        found = true;
        break;
      }
    }
  }
  for (std::size_t k = 0; k < deltas_deg.size(); ++k) {
    const auto& p = paper_runs[k].points[study.point_index];
    study.samples.push_back({deltas_deg[k], p.stereo.a, p.stereo.b - p.stereo.c, p.error_r.norm() * 1e3,
                             robust_runs[k].points[study.point_index].error_r.norm() * 1e3});
  }
  return study;
}

}  // namespace asv::paper

namespace asv::paper {

double linearFitR2(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size() || x.size() < 3) throw InputError("linearFitR2: need >= 3 paired values");
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (!(sxx > 0) || !(syy > 0)) return syy == 0 ? 1.0 : 0.0;
  return sxy * sxy / (sxx * syy);
}

double sidedLinearity(const std::vector<SweepStep>& steps, bool robust, bool use_max) {
  double worst = 1.0;
  for (int side : {-1, 1}) {
    std::vector<double> x, y;
    for (const SweepStep& st : steps) {
      if (st.delta * side < 0) continue;
      const ErrorStats& e = robust ? st.robust : st.paper;
      x.push_back(st.delta);
      y.push_back(use_max ? e.max_mm : e.median_mm);
    }
    worst = std::min(worst, linearFitR2(x, y));
  }
  return worst;
}

std::vector<MonteCarloTrial> runMonteCarlo(const ReferenceSetup& truth, const std::vector<double>& sigmas_px, int trials,
                                           std::uint64_t seed, const std::function<void(int, int)>& progress) {
  if (trials < 1) throw InputError("monte carlo: trials must be >= 1");
  std::vector<MonteCarloTrial> out;
  const int total = trials * static_cast<int>(sigmas_px.size());
  int done = 0;
  for (std::size_t si = 0; si < sigmas_px.size(); ++si) {
    if (!(sigmas_px[si] >= 0.0)) throw InputError("monte carlo: noise sigmas must be >= 0");
    for (int t = 0; t < trials; ++t) {
      MonteCarloTrial row{};
      row.sigma_px = sigmas_px[si];
      row.trial = t;
      const std::uint64_t s = seed + 1000 * si + static_cast<std::uint64_t>(t);
      for (Chain chain : {Chain::Paper, Chain::Robust}) {
        double rot = NAN, trans = NAN, mx = NAN, med = NAN;
        try {
          const CalibratedRig c = calibrateChain(truth, {chain, sigmas_px[si], s});
          const PoseDistance d = distance(c.eMc1, truth.eMc1);
          rot = d.rotation_rad * kDegPerRad;
          trans = d.translation_m * 1e3;
          const ErrorStats e = errorStats(reconstructHemisphere(truth, c.rig(), c.eMc1, {depthMethod(chain)}));
          mx = e.max_mm;
          med = e.median_mm;
        } catch (const Error&) {
          // A failed calibration is recorded as NaN (reported as failures, never dropped silently).
        }
        if (chain == Chain::Paper) {
          row.paper_eMc1_rotation_deg = rot; row.paper_eMc1_translation_mm = trans; row.paper_max_mm = mx; row.paper_median_mm = med;
        } else {
          row.robust_eMc1_rotation_deg = rot; row.robust_eMc1_translation_mm = trans; row.robust_max_mm = mx; row.robust_median_mm = med;
        }
      }
      out.push_back(row);
      if (progress) progress(++done, total);
    }
  }
  return out;
}

}  // namespace asv::paper
