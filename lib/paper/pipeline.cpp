// SPDX-License-Identifier: GPL-2.0-or-later
#include "paper/pipeline.h"

#include <random>

#include "calibration/second_camera.h"
#include "geometry/error.h"

namespace asv::paper {

StereoMethod depthMethod(Chain chain) { return chain == Chain::Paper ? StereoMethod::Paper : StereoMethod::Lsq; }

CalibratedRig calibrateChain(const ReferenceSetup& truth, const ChainOptions& options) {
  if (!(options.pixel_noise_px >= 0.0)) throw InputError("paper chain: pixel noise must be >= 0");
  if (truth.stations.size() < 3) throw InputError("paper chain: at least 3 stations are needed");
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> noise(0.0, options.pixel_noise_px > 0 ? options.pixel_noise_px : 1.0);
  const std::vector<Eigen::Vector3d> grid = truth.gridPoints();
  std::vector<Eigen::Vector2d> xy;
  xy.reserve(grid.size());
  for (const auto& P : grid) xy.emplace_back(P.x(), P.y());

  if (truth.stations.size() < 3) {
    throw InputError("paper pipeline: " + std::to_string(truth.stations.size()) + " stations, the chain needs at least 3 (S0..S3)");
  }
  CalibratedRig out;
  std::vector<Pose> rMe, c1Mo, c2Mo;
  for (const Eigen::VectorXd& q : truth.stations) {
    const Pose rMe_k = truth.robot.forwardKinematics(q);
    rMe.push_back(rMe_k);
    for (int cam = 0; cam < 2; ++cam) {
      const CameraModel& model = cam == 0 ? truth.camera1 : truth.camera2;
      const Pose cMo = (rMe_k * (cam == 0 ? truth.eMc1 : truth.eMc2)).inverse() * truth.rMo;
      std::vector<Eigen::Vector2d> pixels;
      for (const auto& P : grid) {
        Eigen::Vector2d uv = model.project(cMo.act(P));
        if (options.pixel_noise_px > 0) uv += Eigen::Vector2d(noise(rng), noise(rng));
        pixels.push_back(uv);
      }
      TsaiOptions to;
      to.u0 = model.u0();
      to.v0 = model.v0();
      to.mu = model.mu();
      to.refine = options.chain == Chain::Robust;
      const TsaiResult r = calibrateTsai(xy, pixels, to);
      (cam == 0 ? out.tsai1 : out.tsai2).push_back(r);
      (cam == 0 ? c1Mo : c2Mo).push_back(r.cMo);
    }
  }
  HandEyeOptions ho;
  if (options.chain == Chain::Paper) {
    ho.method = HandEyeMethod::Paper;
    ho.all_pairs = false;  // the paper's motions S0->S1, S1->S2, S2->S3
  } else {
    ho.method = HandEyeMethod::Refined;
  }
  out.hand_eye = calibrateHandEye(rMe, c1Mo, HandEyeSetup::EyeInHand, ho);
  out.eMc1 = out.hand_eye.X;
  out.rMo = out.hand_eye.F;
  const auto cameraFrom = [&](const std::vector<TsaiResult>& t, const CameraModel& model) {
    if (options.chain == Chain::Paper) return t.front().camera;  // the S0 calibration
    double fx = 0, k = 0;
    for (const TsaiResult& r : t) {
      fx += r.fx;
      k += r.k;
    }
    const double n = static_cast<double>(t.size());
    return CameraModel(fx / n, model.mu(), model.u0(), model.v0(), k / n, model.width(), model.height());
  };
  out.camera1 = cameraFrom(out.tsai1, truth.camera1);
  out.camera2 = cameraFrom(out.tsai2, truth.camera2);
  if (c1Mo.empty() || c2Mo.empty()) throw DegenerateError("paper pipeline: no camera poses");
  const SecondCameraResult second = options.chain == Chain::Paper
                                        ? calibrateSecondCamera(out.eMc1, {c1Mo.front()}, {c2Mo.front()})
                                        : calibrateSecondCamera(out.eMc1, c1Mo, c2Mo);
  out.eMc2 = second.eMc2;
  out.c2Mc1 = second.c2Mc1;
  return out;
}

ParameterErrors parameterErrors(const ReferenceSetup& truth, const CalibratedRig& c) {
  return {c.camera1.fx() - truth.camera1.fx(), c.camera1.fy() - truth.camera1.fy(), c.camera1.k() - truth.camera1.k(),
          c.camera2.fx() - truth.camera2.fx(), c.camera2.fy() - truth.camera2.fy(), c.camera2.k() - truth.camera2.k(),
          distance(c.eMc1, truth.eMc1),        distance(c.eMc2, truth.eMc2),        distance(c.c2Mc1, truth.c2Mc1()),
          distance(c.rMo, truth.rMo)};
}

}  // namespace asv::paper
