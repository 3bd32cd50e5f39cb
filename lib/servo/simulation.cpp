// SPDX-License-Identifier: GPL-2.0-or-later
#include "servo/simulation.h"

#include <chrono>
#include <future>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "geometry/error.h"
#include "geometry/units.h"

namespace asv {
SimulationResult runSimulation(const Scenario& sc, const std::function<void(int, int)>& progress, SimulationObserver* observer) {
  const auto wall0 = std::chrono::steady_clock::now();
  const StereoPoseEstimator estimator = sc.makeEstimator();
  ServoController controller = sc.makeController();
  SimulatedArm arm(sc.robot, sc.q0);
  StereoCameraSim cameras(sc.scene());

  SimulationResult out;
  for (int step = 0; step < sc.max_steps; ++step) {
    const auto utime = static_cast<std::int64_t>(std::llround(step * sc.dt_s * 1e6));
    StepLog log;
    log.time_s = step * sc.dt_s;
    log.q = arm.q();
    if (observer) observer->jointState(utime, step, arm.q(), arm.qdot());
    const Pose rMe = arm.rMe();
    log.camera_position_m = (rMe * sc.eMc1_true).t;
    const bool occluded = step >= sc.occlusion_start && step < sc.occlusion_end;
    const StereoCameraSim::Frame frame = cameras.capture(rMe, step, occluded);
    cameras.reacquire(frame);
    if (step == 0) {
      out.first1 = frame.image1;
      out.first2 = frame.image2;
    }
    out.last1 = frame.image1;
    out.last2 = frame.image2;
    if (observer) {
      observer->frame(utime, frame);
      observer->features(utime, frame.features1);
      observer->features(utime, frame.features2);
    }
    const TargetEstimate estimate = estimator.estimate(&frame.features1, &frame.features2);
    if (observer) observer->targetPose(utime, step, estimate);
    const auto seen = [&](const CameraFeatures& f) {
      for (const TagDetection& d : f.detections) {
        if (d.id == sc.tag_id) return 1;
      }
      return 0;
    };
    log.tags_seen = seen(frame.features1) + seen(frame.features2);
    const PoseDistance true_err = distance(sc.cdMo * frame.c1Mo_true.inverse(), Pose());
    log.true_translation_mm = true_err.translation_m * 1e3;
    log.true_rotation_deg = true_err.rotation_rad * kDegPerRad;

    const ServoController::Output control = controller.step(estimate, arm.q(), sc.dt_s);
    log.state = control.state;
    log.v_c = control.v_c;
    log.qdot = control.qdot;
    log.estimated_translation_mm = control.estimated_translation_mm;
    log.estimated_rotation_deg = control.estimated_rotation_deg;
    if (observer) {
      observer->command(utime, step, utime, control.qdot);
      observer->status(utime, step, control, controller.iterations());
    }
    if (control.converged) {
      out.log.push_back(log);
      out.converged = true;
      break;
    }
    arm.command(control.qdot);
    for (Eigen::Index i = 0; i < arm.qdot().size(); ++i) {
      out.max_joint_velocity_deg_s = std::max(out.max_joint_velocity_deg_s, std::abs(arm.qdot()[i]) * kDegPerRad);
    }
    arm.step(sc.dt_s);
    out.log.push_back(log);
    if (progress) progress(step + 1, sc.max_steps);
  }
  out.iterations = static_cast<int>(out.log.size());
  out.sim_time_s = out.iterations * sc.dt_s;
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace asv
