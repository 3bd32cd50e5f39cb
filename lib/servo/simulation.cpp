// SPDX-License-Identifier: GPL-2.0-or-later
#include "servo/simulation.h"

#include <array>
#include <chrono>
#include <cmath>
#include <deque>
#include <optional>
#include <random>

#include "geometry/error.h"
#include "geometry/units.h"

namespace asv {
namespace {

/// The controller the scenario asks for, behind one interface: measurements in at the camera
/// rate, commands out at the control rate.
class LoopController {
 public:
  explicit LoopController(const Scenario& sc) {
    // The controllers can be neither copied nor moved: build them in place from the factories'
    // results (a conversion to the prvalue is elided).
    struct Make {
      const Scenario& sc;
      operator ServoController() const { return sc.makeController(); }  // NOLINT(google-explicit-constructor)
      operator TrackingController() const { return sc.makeTrackingController(); }  // NOLINT(google-explicit-constructor)
    };
    if (sc.controller == ControllerKind::Pbvs) pbvs_.emplace(Make{sc});
    else tracking_.emplace(Make{sc});
  }
  void measurement(double t_capture, const Eigen::VectorXd& q_capture, const TargetEstimate& e) {
    if (tracking_) tracking_->measurement(t_capture, q_capture, e);
    else fresh_ = e;
  }
  /// The command for this tick, or none: PBVS computes one per measurement (the command then holds
  /// until the next), the tracking controller one per tick. `fresh` says whether it used a
  /// measurement that no earlier command had.
  std::optional<ServoController::Output> command(double t_act, const Eigen::VectorXd& q, double dt, double frame_dt) {
    if (tracking_) return tracking_->command(t_act, q, dt);
    if (!fresh_) return std::nullopt;
    const TargetEstimate e = *fresh_;
    fresh_.reset();
    return pbvs_->step(e, q, frame_dt);
  }
  int iterations() const { return tracking_ ? tracking_->iterations() : pbvs_->iterations(); }
  /// The target as the controller believes it after its last command: position, velocity.
  std::optional<TargetFilter::State> belief() const {
    if (tracking_ && tracking_->filter().initialized()) return tracking_->lastPrediction();
    return std::nullopt;
  }

 private:
  std::optional<ServoController> pbvs_;
  std::optional<TrackingController> tracking_;
  std::optional<TargetEstimate> fresh_;
};

double rms(double sum_sq, int n) { return n > 0 ? std::sqrt(sum_sq / n) : NAN; }

TrackingFigures trackingFigures(const Scenario& sc, const SimulationResult& r) {
  TrackingFigures f;
  std::vector<TimedError> truth;
  truth.reserve(r.log.size());
  for (const StepLog& l : r.log) truth.push_back({l.capture_s, l.true_translation_mm, l.true_rotation_deg});
  scoreTrueError(sc, truth, r.sim_time_s, f);
  double sz = 0, sl = 0, sv = 0;
  int nv = 0;
  bool inside = false;
  for (const StepLog& l : r.log) {
    if (l.capture_s < f.from_s) continue;
    f.lost_steps += l.state == ServoState::TargetLost;
    f.unseen_steps += l.cameras_used == 0;
    inside = inside || (l.estimated_translation_mm <= sc.tracking_tolerance_mm && l.estimated_rotation_deg <= sc.tracking_tolerance_deg);
    if (l.estimate_error_c1_mm.allFinite()) {
      ++f.estimate_frames;
      sz += l.estimate_error_c1_mm.z() * l.estimate_error_c1_mm.z();
      sl += l.estimate_error_c1_mm.head<2>().squaredNorm();
    }
    if (l.target_velocity_estimated_m_s.allFinite()) {
      ++nv;
      sv += (l.target_velocity_estimated_m_s - l.target_velocity_true_m_s).squaredNorm();
    }
  }
  f.estimate_rms_depth_mm = rms(sz, f.estimate_frames);
  f.estimate_rms_lateral_mm = rms(sl, f.estimate_frames);
  f.velocity_rms_error_m_s = rms(sv, nv);
  if (sc.occlusion_end > sc.occlusion_start && sc.occlusion_start >= 0) {
    for (std::size_t k = static_cast<std::size_t>(sc.occlusion_end); k < r.log.size(); ++k) {
      const StepLog& l = r.log[k];
      if (std::isnan(f.reacquired_after_frames) && l.cameras_used > 0) f.reacquired_after_frames = static_cast<double>(k) - sc.occlusion_end;
      if (l.true_translation_mm <= sc.tracking_tolerance_mm && l.true_rotation_deg <= sc.tracking_tolerance_deg) {
        f.back_in_tolerance_after_s = l.capture_s - sc.occlusion_end * sc.dt_s;
        break;
      }
    }
  }
  const StepLog* last = r.log.empty() ? nullptr : &r.log.back();
  f.tracked = last && f.frames > 0 && inside && last->cameras_used > 0 && last->state != ServoState::TargetLost;
  return f;
}

}  // namespace

void scoreTrueError(const Scenario& sc, const std::vector<TimedError>& samples, double to_s, TrackingFigures& f) {
  f.from_s = sc.target_motion.start_s + sc.tracking_settle_s;
  f.to_s = to_s;
  f.target_speed_m_s = sc.target_motion.speed();
  f.frames = 0;
  double st = 0, sr = 0;
  f.max_translation_mm = f.max_rotation_deg = 0;
  for (const TimedError& e : samples) {
    if (e.t_s < f.from_s) continue;
    ++f.frames;
    st += e.translation_mm * e.translation_mm;
    sr += e.rotation_deg * e.rotation_deg;
    f.max_translation_mm = std::max(f.max_translation_mm, e.translation_mm);
    f.max_rotation_deg = std::max(f.max_rotation_deg, e.rotation_deg);
  }
  f.rms_translation_mm = rms(st, f.frames);
  f.rms_rotation_deg = rms(sr, f.frames);
  if (f.frames == 0) f.max_translation_mm = f.max_rotation_deg = NAN;
}

SimulationResult runSimulation(const Scenario& sc, const std::function<void(int, int)>& progress, SimulationObserver* observer) {
  const auto wall0 = std::chrono::steady_clock::now();
  StereoPoseEstimator estimator = sc.makeEstimator();
  LoopController controller(sc);
  SimulatedArm arm(sc.robot, sc.q0);
  // Active cameras: each camera's joints integrated as a small arm of their own (velocity and
  // position limits), read through encoders, believed on the calibrated eMci(0).
  const ActiveCameras* active = sc.active ? &*sc.active : nullptr;
  std::optional<SimulatedArm> camera_joints[2];
  std::optional<CameraMount> believed[2];
  std::mt19937_64 encoder_rng(active ? active->seed : 0);
  if (active) {
    for (int k = 0; k < 2; ++k) {
      const CameraMount& m = active->truth(k + 1);
      if (m.chain()) camera_joints[k].emplace(*m.chain(), active->theta0[k]);
      believed[k].emplace(active->model(k + 1, k == 0 ? sc.eMc1 : sc.eMc2));
    }
  }
  const auto thetaOf = [&](int k) { return camera_joints[k] ? camera_joints[k]->q() : Eigen::VectorXd(); };
  const auto rateOf = [&](int k) { return camera_joints[k] ? camera_joints[k]->qdot() : Eigen::VectorXd(); };
  StereoCameraSim cameras(sc.scene());
  const auto loop0 = std::chrono::steady_clock::now();
  const auto since = [](std::chrono::steady_clock::time_point t0) { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  std::optional<std::chrono::steady_clock::time_point> last_open;
  const LoopTiming& timing = sc.timing;
  const double frame_dt = sc.dt_s;
  const double control_dt = timing.control_rate_hz > 0 ? 1.0 / timing.control_rate_hz : frame_dt;
  const int frames = sc.frames();
  const double end_s = frames * frame_dt;
  const bool stop_at_convergence = !sc.moving();
  const auto utimeOf = [](double t) { return static_cast<std::int64_t>(std::llround(t * 1e6)); };

  SimulationResult out;
  out.moving = sc.moving();
  out.timing = timing;
  out.controller = sc.controller;
  out.cameras = sc.cameras;
  out.log.reserve(static_cast<std::size_t>(frames));

  // The event clock. Events at the same instant run in this order: a frame opens, it closes
  // (render, detect, estimate), a pose reaches the controller, the controller runs, a command
  // reaches the arm. With no delays and one command per frame this is the frame-synchronous loop.
  double t = 0;  // the arm is integrated up to t
  const auto advance = [&](double to) {
    if (to > t) {
      arm.step(to - t);
      for (auto& j : camera_joints) {
        if (j) j->step(to - t);
      }
      t = to;
    }
  };
  struct Open {
    int frame;
    Pose rMe;
    Eigen::VectorXd q;
    std::array<Eigen::VectorXd, 2> theta;  // the true camera joints as the shutter opens (active cameras)
  };
  struct Pending {
    double at;
    int frame;
    double capture_s;
    Eigen::VectorXd q_capture;
    TargetEstimate estimate;
  };
  std::optional<Open> open;
  std::deque<Pending> poses;
  std::deque<std::pair<double, Eigen::VectorXd>> commands;
  std::deque<int> awaiting;  // frames whose pose reached the controller and no command used yet
  struct LastExposure {
    StereoCameraSim::Exposure x;
    int frame;
    bool occluded;
  };
  std::optional<LastExposure> first_exposure, last_exposure;  // the report's frames, drawn whole after the run
  int next_frame = 0;
  long tick = 0;
  bool stop = false;
  const auto seen = [&](const CameraFeatures& f) {
    for (const TagDetection& d : f.detections) {
      if (d.id == sc.tag_id) return 1;
    }
    return 0;
  };

  while (!stop) {
    const double t_open = next_frame < frames ? next_frame * frame_dt : INFINITY;
    const double t_close = open ? open->frame * frame_dt + timing.exposure_s : INFINITY;
    const double t_pose = poses.empty() ? INFINITY : poses.front().at;
    const double t_tick = static_cast<double>(tick) * control_dt;
    const double t_cmd = commands.empty() ? INFINITY : commands.front().first;
    const double t_next = std::min({t_open, t_close, t_pose, t_tick, t_cmd});
    if (!(t_next < end_s - 1e-12)) break;
    advance(t_next);
    if (t_next == t_open && !open) {
      const auto now = std::chrono::steady_clock::now();
      if (last_open && !out.log.empty()) out.log.back().step_wall_s = std::chrono::duration<double>(now - *last_open).count();
      last_open = now;
      open = Open{next_frame, arm.rMe(), arm.q(), {{thetaOf(0), thetaOf(1)}}};
      StepLog log;
      log.time_s = t_open;
      log.q = arm.q();
      log.theta1 = open->theta[0];
      log.theta2 = open->theta[1];
      log.camera_position_m = (open->rMe * (active ? active->true1.eMc(open->theta[0]) : sc.eMc1_true)).t;
      if (observer) {
        const auto t0 = std::chrono::steady_clock::now();
        observer->jointState(utimeOf(t_open), next_frame, arm.q(), arm.qdot());
        log.observer_wall_s += since(t0);
      }
      out.log.push_back(log);
      ++next_frame;
      if (progress) progress(next_frame, frames);
      continue;
    }
    if (t_next == t_close && open) {
      const int k = open->frame;
      StepLog& log = out.log[static_cast<std::size_t>(k)];
      log.capture_s = log.time_s + 0.5 * timing.exposure_s;
      const bool occluded = k >= sc.occlusion_start && k < sc.occlusion_end;
      StereoCameraSim::Exposure x{open->rMe, arm.rMe(), sc.rMoAt(log.time_s), sc.rMoAt(t)};
      x.t_open_s = log.time_s;
      if (active) {
        // The camera joints move little in an exposure: their pose as the shutter opened.
        x.eMc1_true = active->true1.eMc(open->theta[0]);
        x.eMc2_true = active->true2.eMc(open->theta[1]);
      }
      // Frames are drawn whole only when images are mirrored; the report's first and last frames
      // are drawn whole after the run, off the loop's clock (the same seeds and poses: the same pixels).
      cameras.setWholeFrames(observer && observer->wantsImages());
      auto t0 = std::chrono::steady_clock::now();
      const StereoCameraSim::Frame frame = cameras.capture(x, k, occluded, sc.motion_blur);
      log.capture_wall_s = since(t0);
      t0 = std::chrono::steady_clock::now();
      cameras.reacquire(frame);
      log.reacquire_wall_s = since(t0);
      log.render_wall_s = frame.render_s;
      log.detect_wall_s = frame.detect_s;
      if (k == 0) {
        // (A realistic frame not drawn whole carries empty images, drawn after the run: ViSP's
        // copy of an empty image passes a null pointer to memcpy, so it is not copied.)
        if (frame.image1.getSize() > 0) out.first1 = frame.image1;
        if (frame.image2.getSize() > 0) out.first2 = frame.image2;
        first_exposure = LastExposure{x, k, occluded};
      }
      last_exposure = LastExposure{x, k, occluded};
      if (!sc.realistic) {
        out.last1 = frame.image1;
        out.last2 = frame.image2;
      }
      const std::int64_t capture_utime = utimeOf(log.capture_s);
      if (observer) {
        t0 = std::chrono::steady_clock::now();
        observer->frame(capture_utime, frame);
        observer->features(capture_utime, frame.features1);
        observer->features(capture_utime, frame.features2);
        log.observer_wall_s += since(t0);
      }
      const bool mono = sc.cameras == CameraMode::Mono;
      t0 = std::chrono::steady_clock::now();
      Pose eMc_believed[2] = {sc.eMc1, sc.eMc2};
      Eigen::VectorXd reading[2];
      if (active) {
        // The rig of this frame from the encoders read at capture, on the believed joints.
        for (int c = 0; c < 2; ++c) {
          reading[c] = active->encoders[c].read(open->theta[c], encoder_rng);
          eMc_believed[c] = believed[c]->eMc(active->believed(c + 1, reading[c]));
        }
        estimator.setRig(eMc_believed[0], eMc_believed[1]);
      }
      const TargetEstimate estimate = estimator.estimate(&frame.features1, mono ? nullptr : &frame.features2);
      log.estimate_wall_s = since(t0);
      log.foreign_detections = estimate.foreign;
      log.wrong_size = estimate.wrong_size;
      log.ambiguous = estimate.ambiguous;
      TargetEstimate servoed = estimate;
      if (active && servoed.c1Mo) servoed.c1Mo = eMc_believed[0] * *servoed.c1Mo;  // eMo: the hand is the servoed frame
      if (observer) {
        t0 = std::chrono::steady_clock::now();
        if (active) {
          const CameraJointLayout layout = active->layout();
          observer->cameraJoints(capture_utime, k, layout.join(reading[0], reading[1]), layout.join(rateOf(0), rateOf(1)));
        }
        observer->targetPose(capture_utime, k, servoed, active ? "e" : "c1");
        log.observer_wall_s += since(t0);
      }
      log.tags_seen = seen(frame.features1) + seen(frame.features2);
      log.cameras_used = estimate.cameras;
      // The servoed frame's TRUE error: camera 1 (fixed rig) or the hand (active cameras).
      const Pose sMo_true = active ? *x.eMc1_true * frame.c1Mo_true : frame.c1Mo_true;
      const PoseDistance true_err = distance(sc.servoGoal() * sMo_true.inverse(), Pose());
      log.true_translation_mm = true_err.translation_m * 1e3;
      log.true_rotation_deg = true_err.rotation_rad * kDegPerRad;
      const Pose rMo_true = sc.rMoAt(log.capture_s);
      log.target_true_m = rMo_true.t;
      log.target_velocity_true_m_s = sc.target_motion.twist(sc.rMo, log.capture_s).v;
      if (estimate.c1Mo) {
        log.estimate_error_c1_mm = (estimate.c1Mo->t - frame.c1Mo_true.t) * 1e3;
        log.estimate_rotation_error_deg = angularDistance(estimate.c1Mo->q, frame.c1Mo_true.q) * kDegPerRad;
      }
      // The joints at mid-exposure, as a driver interpolates its encoder stream to the image's stamp.
      const Eigen::VectorXd q_capture = 0.5 * (open->q + arm.q());
      log.available_s = t + timing.processing_s;
      if (active && active->gaze_enabled) {
        // Gaze: each camera turns to centre the tag where this frame's estimate puts it; no estimate, no motion.
        const Jacobian eJe = sc.robot.jacobianTool(arm.q());
        const Eigen::Matrix<double, 6, 1> v_e = eJe * arm.qdot();
        for (int c = 0; c < 2; ++c) {
          if (!camera_joints[c]) continue;
          Eigen::VectorXd rate = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(believed[c]->dof()));
          if (estimate.c1Mo) {
            const Pose& eMc = eMc_believed[c];
            const Eigen::Vector3d cP = (eMc.inverse() * eMc_believed[0] * *estimate.c1Mo).t;
            const Eigen::VectorXd theta_now = active->believed(c + 1, active->encoders[c].read(camera_joints[c]->q(), encoder_rng));
            rate = gazeStep(*believed[c], eMc, theta_now, cP, v_e, active->gaze, frame_dt);
          }
          camera_joints[c]->command(rate);
        }
      }
      poses.push_back({log.available_s, k, log.capture_s, q_capture, servoed});
      open.reset();
      continue;
    }
    if (t_next == t_pose) {
      const Pending p = poses.front();
      poses.pop_front();
      controller.measurement(p.capture_s, p.q_capture, p.estimate);
      awaiting.push_back(p.frame);
      continue;
    }
    if (t_next == t_tick) {
      const long seq = tick++;
      const double t_act = t + timing.command_delay_s;
      const Eigen::VectorXd q_act = arm.q() + arm.qdot() * timing.command_delay_s;
      std::optional<ServoController::Output> control;
      const auto c0 = std::chrono::steady_clock::now();
      try {
        control = controller.command(t_act, sc.robot.positionLimitViolations(q_act).empty() ? q_act : arm.q(), control_dt, frame_dt);
      } catch (const DegenerateError&) {
        control = ServoController::Output();  // a singular step commands zero, never a jump
        control->qdot = Eigen::VectorXd::Zero(arm.q().size());
      }
      const double control_s = since(c0);
      if (!out.log.empty()) out.log.back().control_wall_s += control_s;
      if (!control) continue;
      if (observer) {
        const auto t0 = std::chrono::steady_clock::now();
        observer->command(utimeOf(t), seq, utimeOf(t), control->qdot);
        observer->status(utimeOf(t), seq, *control, controller.iterations());
        if (!out.log.empty()) out.log.back().observer_wall_s += since(t0);
      }
      const std::optional<TargetFilter::State> belief = controller.belief();
      for (int k : awaiting) {
        StepLog& log = out.log[static_cast<std::size_t>(k)];
        log.state = control->state;
        log.v_c = control->v_c;
        log.qdot = control->qdot;
        log.estimated_translation_mm = control->estimated_translation_mm;
        log.estimated_rotation_deg = control->estimated_rotation_deg;
        log.command_s = t_act;
        if (belief) {
          log.target_estimated_m = belief->rMo.t;
          log.target_velocity_estimated_m_s = belief->v;
        }
      }
      const bool consumed = !awaiting.empty();
      awaiting.clear();
      if (consumed && control->converged && stop_at_convergence) {
        out.converged = true;
        out.log.resize(static_cast<std::size_t>(next_frame));
        stop = true;
        continue;
      }
      commands.emplace_back(t_act, control->qdot);
      continue;
    }
    if (t_next == t_cmd) {
      arm.command(commands.front().second);
      commands.pop_front();
      for (Eigen::Index i = 0; i < arm.qdot().size(); ++i) {
        out.max_joint_velocity_deg_s = std::max(out.max_joint_velocity_deg_s, std::abs(arm.qdot()[i]) * kDegPerRad);
      }
      continue;
    }
  }
  if (!stop) advance(end_s);
  // A frame still exposed when the run ended has no picture: it is not part of the run.
  if (open) out.log.pop_back();
  if (last_open && !out.log.empty() && out.log.back().step_wall_s == 0) out.log.back().step_wall_s = since(*last_open);
  out.wall_time_s = since(loop0);
  out.setup_wall_s = std::chrono::duration<double>(loop0 - wall0).count();
  const StereoCameraSim::SparseCounts sparse = cameras.sparseCounts();
  out.sparse_regions = sparse.regions;
  out.sparse_redrawn = sparse.redrawn;
  if (sc.realistic) {
    // The report's first and last frames, drawn whole as they were captured (the same seeds and poses).
    const auto whole = [&](const std::optional<LastExposure>& e, vpImage<unsigned char>& image1, vpImage<unsigned char>& image2) {
      if (!e) return;
      StereoCameraSim::Frame f;
      f.whole1 = f.whole2 = false;
      cameras.drawWhole(e->x, e->frame, e->occluded, sc.motion_blur, f);
      image1 = f.image1;
      image2 = f.image2;
    };
    if (!(observer && observer->wantsImages())) whole(first_exposure, out.first1, out.first2);
    whole(last_exposure, out.last1, out.last2);
  }
  for (StepLog& l : out.log) {
    if (l.qdot.size() == 0) l.qdot = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(sc.robot.dof()));
  }
  out.iterations = static_cast<int>(out.log.size());
  out.sim_time_s = stop ? out.iterations * sc.dt_s : end_s;
  if (out.moving) out.tracking = trackingFigures(sc, out);
  return out;
}

}  // namespace asv
