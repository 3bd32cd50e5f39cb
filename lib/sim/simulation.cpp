// SPDX-License-Identifier: GPL-2.0-or-later
#include "sim/simulation.h"

#include <algorithm>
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
  for (const StepLog& l : r.log) {
    if (l.capture_s < f.from_s) continue;
    f.lost_steps += l.state == ServoState::TargetLost;
    f.unseen_steps += l.cameras_used == 0;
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
  return f;
}

}  // namespace

void scoreTrueError(const Scenario& sc, const std::vector<TimedError>& samples, double to_s, TrackingFigures& f) {
  f.from_s = sc.target_motion.start_s + sc.tracking_settle_s;
  f.to_s = to_s;
  f.target_speed_m_s = sc.target_motion.speed();
  f.frames = 0;
  double st = 0, sr = 0;
  int inside = 0;
  f.max_translation_mm = f.max_rotation_deg = 0;
  for (const TimedError& e : samples) {
    if (e.t_s < f.from_s) continue;
    ++f.frames;
    inside += e.translation_mm <= sc.tracking_tolerance_mm && e.rotation_deg <= sc.tracking_tolerance_deg;
    st += e.translation_mm * e.translation_mm;
    sr += e.rotation_deg * e.rotation_deg;
    f.max_translation_mm = std::max(f.max_translation_mm, e.translation_mm);
    f.max_rotation_deg = std::max(f.max_rotation_deg, e.rotation_deg);
  }
  f.rms_translation_mm = rms(st, f.frames);
  f.rms_rotation_deg = rms(sr, f.frames);
  if (f.frames == 0) f.max_translation_mm = f.max_rotation_deg = NAN;
  // Judged on the TRUE error over the whole window, never on the estimate the controller saw.
  f.tracked_fraction = f.frames > 0 ? static_cast<double>(inside) / f.frames : 0.0;
  f.tracked = f.frames > 0 && f.tracked_fraction >= TrackingFigures::kTrackedFraction;
}

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
std::int64_t utimeOf(double t) { return static_cast<std::int64_t>(std::llround(t * 1e6)); }

/// Active cameras in the loop: each camera's joints integrated as a small arm of their own
/// (velocity and position limits), read through encoders, believed on the calibrated eMci(0).
class CameraHeads {
 public:
  explicit CameraHeads(const Scenario& sc) : active_(sc.active ? &*sc.active : nullptr), rng_(active_ ? active_->seed : 0) {
    if (!active_) return;
    for (int k = 0; k < 2; ++k) {
      const CameraMount& m = active_->truth(k + 1);
      if (m.chain()) joints_[k].emplace(*m.chain(), active_->theta0[k]);
      believed_[k].emplace(active_->model(k + 1, k == 0 ? sc.eMc1 : sc.eMc2));
    }
  }
  const ActiveCameras* active() const { return active_; }
  Eigen::VectorXd theta(int k) const { return joints_[k] ? joints_[k]->q() : Eigen::VectorXd(); }
  Eigen::VectorXd rate(int k) const { return joints_[k] ? joints_[k]->qdot() : Eigen::VectorXd(); }
  void step(double dt) {
    for (auto& j : joints_) {
      if (j) j->step(dt);
    }
  }
  /// The rig of a frame from the encoders read at capture (`theta` the true joints then), on the
  /// believed joints: eMc of each camera, and the readings.
  void believedRig(const std::array<Eigen::VectorXd, 2>& theta, Pose (&eMc)[2], Eigen::VectorXd (&reading)[2]) {
    for (int c = 0; c < 2; ++c) {
      reading[c] = active_->encoders[c].read(theta[c], rng_);
      eMc[c] = believed_[c]->eMc(active_->believed(c + 1, reading[c]));
    }
  }
  /// Gaze: each camera turns to centre the tag where this frame's estimate puts it (c1Mo, camera
  /// 1's frame); no estimate, no motion.
  void gaze(const std::optional<Pose>& c1Mo, const Pose (&eMc)[2], const Eigen::Matrix<double, 6, 1>& v_e, double frame_dt) {
    for (int c = 0; c < 2; ++c) {
      if (!joints_[c]) continue;
      Eigen::VectorXd rate = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(believed_[c]->dof()));
      if (c1Mo) {
        const Eigen::Vector3d cP = (eMc[c].inverse() * eMc[0] * *c1Mo).t;
        const Eigen::VectorXd theta_now = active_->believed(c + 1, active_->encoders[c].read(joints_[c]->q(), rng_));
        rate = gazeStep(*believed_[c], eMc[c], theta_now, cP, v_e, active_->gaze, frame_dt);
      }
      joints_[c]->command(rate);
    }
  }

 private:
  const ActiveCameras* active_;
  std::optional<SimulatedArm> joints_[2];
  std::optional<CameraMount> believed_[2];
  std::mt19937_64 rng_;
};

/// The simulated loop on its event clock (docs/tracking.md §3). Events at the same instant run in
/// this order: a frame opens, it closes (render, detect, estimate), a pose reaches the controller,
/// the controller runs, a command reaches the arm. With no delays and one command per frame this is
/// the frame-synchronous loop. Each event is a method; run() picks the next one.
class SimulationLoop {
 public:
  SimulationLoop(const Scenario& sc, const std::function<void(int, int)>& progress, SimulationObserver* observer)
      : cameras_(sc.scene()), controller_(sc), sc_(sc), progress_(progress), observer_(observer), timing_(sc.timing), frame_dt_(sc.dt_s),
        control_dt_(timing_.control_rate_hz > 0 ? 1.0 / timing_.control_rate_hz : frame_dt_), end_s_(sc.frames() * frame_dt_),
        arm_(sc.robot, sc.q0), estimator_(sc.makeEstimator()), heads_(sc), frames_(sc.frames()) {
    out_.moving = sc.moving();
    out_.timing = timing_;
    out_.controller = sc.controller;
    out_.cameras = sc.cameras;
    out_.log.reserve(static_cast<std::size_t>(frames_));
    arm_.setShaping(sc.command_shaping);
  }

  SimulationResult run(Clock::time_point wall0) {
    loop0_ = Clock::now();
    while (!stop_) {
      const double t_open = next_frame_ < frames_ ? next_frame_ * frame_dt_ : INFINITY;
      const double t_close = open_ ? open_->frame * frame_dt_ + timing_.exposure_s : INFINITY;
      const double t_pose = poses_.empty() ? INFINITY : poses_.front().at;
      const double t_tick = static_cast<double>(tick_) * control_dt_;
      const double t_cmd = commands_.empty() ? INFINITY : commands_.front().first;
      const double t_next = std::min({t_open, t_close, t_pose, t_tick, t_cmd});
      if (!(t_next < end_s_ - 1e-12)) break;
      advance(t_next);
      if (t_next == t_open && !open_) openFrame();
      else if (t_next == t_close && open_) closeFrame();
      else if (t_next == t_pose) deliverPose();
      else if (t_next == t_tick) controlTick();
      else if (t_next == t_cmd) applyCommand();
    }
    return finish(wall0);
  }

 private:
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
  struct Exposed {
    StereoCameraSim::Exposure x;
    int frame;
    bool occluded;
  };

  /// The arm (and the camera joints) integrated up to `to`.
  void advance(double to) {
    if (to <= t_) return;
    arm_.step(to - t_);
    heads_.step(to - t_);
    t_ = to;
    // A Franka-style reflex (limits: abort) ends the run: the arm will not move again.
    if (arm_.aborted()) stop_ = true;
  }

  /// A shutter opens: the frame's log row, the joints as they are.
  void openFrame() {
    const double t_open = next_frame_ * frame_dt_;
    const auto now = Clock::now();
    if (last_open_ && !out_.log.empty()) out_.log.back().step_wall_s = std::chrono::duration<double>(now - *last_open_).count();
    last_open_ = now;
    open_ = Open{next_frame_, arm_.rMe(), arm_.encoders(), {{heads_.theta(0), heads_.theta(1)}}};
    StepLog log;
    log.time_s = t_open;
    log.q = arm_.q();
    arm_.takePeaks(log.acceleration_ratio, log.jerk_ratio);
    log.theta1 = open_->theta[0];
    log.theta2 = open_->theta[1];
    const ActiveCameras* active = heads_.active();
    log.camera_position_m = (open_->rMe * (active ? active->true1.eMc(open_->theta[0]) : sc_.eMc1_true)).t;
    if (observer_) {
      const auto t0 = Clock::now();
      observer_->jointState(utimeOf(t_open), next_frame_, arm_.q(), arm_.qdot());
      log.observer_wall_s += since(t0);
    }
    out_.log.push_back(log);
    ++next_frame_;
    if (progress_) progress_(next_frame_, frames_);
  }

  /// The shutter closes: capture, estimate, score the frame; the pose leaves for the controller.
  void closeFrame() {
    const int k = open_->frame;
    StepLog& log = out_.log[static_cast<std::size_t>(k)];
    log.capture_s = log.time_s + 0.5 * timing_.exposure_s;
    const bool occluded = k >= sc_.occlusion_start && k < sc_.occlusion_end;
    StereoCameraSim::Exposure x{open_->rMe, arm_.rMe(), sc_.rMoAt(log.time_s), sc_.rMoAt(t_)};
    x.t_open_s = log.time_s;
    if (const ActiveCameras* active = heads_.active()) {
      // The camera joints move little in an exposure: their pose as the shutter opened.
      x.eMc1_true = active->true1.eMc(open_->theta[0]);
      x.eMc2_true = active->true2.eMc(open_->theta[1]);
    }
    const StereoCameraSim::Frame frame = capture(x, k, occluded, log);
    Pose eMc_believed[2] = {sc_.eMc1, sc_.eMc2};
    Eigen::VectorXd reading[2];
    const TargetEstimate estimate = estimateTarget(frame, log, eMc_believed, reading);
    TargetEstimate servoed = estimate;
    if (heads_.active() && servoed.c1Mo) servoed.c1Mo = eMc_believed[0] * *servoed.c1Mo;  // eMo: the hand is the servoed frame
    if (observer_) observeEstimate(k, log, servoed, reading);
    score(x, frame, estimate, log);
    // The joints at mid-exposure, as a driver interpolates its encoder stream to the image's stamp.
    const Eigen::VectorXd q_capture = 0.5 * (open_->q + arm_.encoders());
    log.available_s = t_ + timing_.processing_s;
    if (heads_.active() && heads_.active()->gaze_enabled) {
      const Eigen::Matrix<double, 6, 1> v_e = sc_.robot.jacobianTool(arm_.encoders()) * arm_.qdot();
      heads_.gaze(estimate.c1Mo, eMc_believed, v_e, frame_dt_);
    }
    poses_.push_back({log.available_s, k, log.capture_s, q_capture, servoed});
    open_.reset();
  }

  /// Both cameras' frame k, its images kept for the report and mirrored to the observer.
  StereoCameraSim::Frame capture(const StereoCameraSim::Exposure& x, int k, bool occluded, StepLog& log) {
    // Frames are drawn whole only when images are mirrored; the report's first and last frames
    // are drawn whole after the run, off the loop's clock (the same seeds and poses: the same pixels).
    cameras_.setWholeFrames(observer_ && observer_->wantsImages());
    auto t0 = Clock::now();
    StereoCameraSim::Frame frame = cameras_.capture(x, k, occluded, sc_.motion_blur);
    log.capture_wall_s = since(t0);
    t0 = Clock::now();
    cameras_.reacquire(frame);
    log.reacquire_wall_s = since(t0);
    log.render_wall_s = frame.render_s;
    log.detect_wall_s = frame.detect_s;
    if (k == 0) {
      // (A realistic frame not drawn whole carries empty images, drawn after the run: ViSP's
      // copy of an empty image passes a null pointer to memcpy, so it is not copied.)
      if (frame.image1.getSize() > 0) out_.first1 = frame.image1;
      if (frame.image2.getSize() > 0) out_.first2 = frame.image2;
      first_exposure_ = Exposed{x, k, occluded};
    }
    last_exposure_ = Exposed{x, k, occluded};
    if (!sc_.realistic) {
      out_.last1 = frame.image1;
      out_.last2 = frame.image2;
    }
    if (observer_) {
      t0 = Clock::now();
      const std::int64_t capture_utime = utimeOf(log.capture_s);
      observer_->frame(capture_utime, frame);
      observer_->features(capture_utime, frame.features1);
      observer_->features(capture_utime, frame.features2);
      log.observer_wall_s += since(t0);
    }
    return frame;
  }

  /// The target's pose from the frame's features, on this frame's believed rig (active cameras:
  /// from the encoders, `reading`); eMc_believed gets that rig.
  TargetEstimate estimateTarget(const StereoCameraSim::Frame& frame, StepLog& log, Pose (&eMc_believed)[2], Eigen::VectorXd (&reading)[2]) {
    const auto t0 = Clock::now();
    if (heads_.active()) {
      heads_.believedRig(open_->theta, eMc_believed, reading);
      estimator_.setRig(eMc_believed[0], eMc_believed[1]);
    }
    const bool mono = sc_.cameras == CameraMode::Mono;
    TargetEstimate estimate = estimator_.estimate(&frame.features1, mono ? nullptr : &frame.features2);
    log.estimate_wall_s = since(t0);
    log.foreign_detections = estimate.foreign;
    log.wrong_size = estimate.wrong_size;
    log.ambiguous = estimate.ambiguous;
    return estimate;
  }

  /// Frame k's estimate of the servoed frame (and the camera joints' readings) to the observer.
  void observeEstimate(int k, StepLog& log, const TargetEstimate& servoed, const Eigen::VectorXd (&reading)[2]) {
    const auto t0 = Clock::now();
    const std::int64_t capture_utime = utimeOf(log.capture_s);
    const ActiveCameras* active = heads_.active();
    if (active) {
      const CameraJointLayout layout = active->layout();
      observer_->cameraJoints(capture_utime, k, layout.join(reading[0], reading[1]), layout.join(heads_.rate(0), heads_.rate(1)));
    }
    observer_->targetPose(capture_utime, k, servoed, active ? "e" : "c1");
    log.observer_wall_s += since(t0);
  }

  /// The frame's TRUE errors: of the servoed frame (camera 1, or the hand with active cameras), of
  /// the estimate, and the target's true motion.
  void score(const StereoCameraSim::Exposure& x, const StereoCameraSim::Frame& frame, const TargetEstimate& estimate, StepLog& log) const {
    const auto seen = [&](const CameraFeatures& f) {
      return std::any_of(f.detections.begin(), f.detections.end(), [&](const TagDetection& d) { return d.id == sc_.tag_id; }) ? 1 : 0;
    };
    log.tags_seen = seen(frame.features1) + seen(frame.features2);
    log.cameras_used = estimate.cameras;
    const Pose sMo_true = heads_.active() ? *x.eMc1_true * frame.c1Mo_true : frame.c1Mo_true;
    const PoseDistance true_err = distance(sc_.servoGoal() * sMo_true.inverse(), Pose());
    log.true_translation_mm = true_err.translation_m * 1e3;
    log.true_rotation_deg = true_err.rotation_rad * kDegPerRad;
    log.target_true_m = sc_.rMoAt(log.capture_s).t;
    log.target_velocity_true_m_s = sc_.target_motion.twist(sc_.rMo, log.capture_s).v;
    if (estimate.c1Mo) {
      log.estimate_error_c1_mm = (estimate.c1Mo->t - frame.c1Mo_true.t) * 1e3;
      log.estimate_rotation_error_deg = angularDistance(estimate.c1Mo->q, frame.c1Mo_true.q) * kDegPerRad;
    }
  }

  /// A pose reaches the controller.
  void deliverPose() {
    const Pending p = poses_.front();
    poses_.pop_front();
    controller_.measurement(p.capture_s, p.q_capture, p.estimate);
    awaiting_.push_back(p.frame);
  }

  /// The controller's tick: a command (a singular step commands zero, never a jump), logged on the
  /// frames it answers; on a still target, the run stops at convergence.
  void controlTick() {
    const long seq = tick_++;
    const double t_act = t_ + timing_.command_delay_s;
    // The command moves the joints only after the arm's own delay (its latency and velocity loop):
    // the prediction looks that much further ahead.
    const double ahead = timing_.command_delay_s + arm_.effectiveDelay();
    const Eigen::VectorXd q_now = arm_.encoders();
    const Eigen::VectorXd q_act = q_now + arm_.qdot() * ahead;
    std::optional<ServoController::Output> control;
    const auto c0 = Clock::now();
    try {
      control = controller_.command(t_ + ahead, sc_.robot.positionLimitViolations(q_act).empty() ? q_act : q_now, control_dt_, frame_dt_);
    } catch (const DegenerateError&) {
      control = ServoController::Output();
      control->qdot = Eigen::VectorXd::Zero(arm_.q().size());
    }
    if (!out_.log.empty()) out_.log.back().control_wall_s += since(c0);
    if (!control) return;
    if (observer_) {
      const auto t0 = Clock::now();
      observer_->command(utimeOf(t_), seq, utimeOf(t_), control->qdot);
      observer_->status(utimeOf(t_), seq, *control, controller_.iterations());
      if (!out_.log.empty()) out_.log.back().observer_wall_s += since(t0);
    }
    logCommand(*control, t_act);
    const bool consumed = !awaiting_.empty();
    awaiting_.clear();
    if (consumed && control->converged && !sc_.moving()) {
      out_.converged = true;
      out_.log.resize(static_cast<std::size_t>(next_frame_));
      stop_ = true;
      return;
    }
    commands_.emplace_back(t_act, control->qdot);
  }

  /// The command on the log rows of the frames whose poses it is the first to use.
  void logCommand(const ServoController::Output& control, double t_act) {
    const std::optional<TargetFilter::State> belief = controller_.belief();
    for (int k : awaiting_) {
      StepLog& log = out_.log[static_cast<std::size_t>(k)];
      log.state = control.state;
      log.v_c = control.v_c;
      log.qdot = control.qdot;
      log.estimated_translation_mm = control.estimated_translation_mm;
      log.estimated_rotation_deg = control.estimated_rotation_deg;
      log.command_s = t_act;
      if (belief) {
        log.target_estimated_m = belief->rMo.t;
        log.target_velocity_estimated_m_s = belief->v;
      }
    }
  }

  /// A command reaches the arm.
  void applyCommand() {
    arm_.command(commands_.front().second);
    commands_.pop_front();
    for (Eigen::Index i = 0; i < arm_.qdot().size(); ++i) {
      out_.max_joint_velocity_deg_s = std::max(out_.max_joint_velocity_deg_s, std::abs(arm_.qdot()[i]) * kDegPerRad);
    }
  }

  /// The run's end: the last partial frame dropped, the report's frames drawn whole, the figures.
  SimulationResult finish(Clock::time_point wall0) {
    if (!stop_) advance(end_s_);
    // A frame still exposed when the run ended has no picture: it is not part of the run.
    if (open_) out_.log.pop_back();
    if (last_open_ && !out_.log.empty() && out_.log.back().step_wall_s == 0) out_.log.back().step_wall_s = since(*last_open_);
    out_.wall_time_s = since(loop0_);
    out_.setup_wall_s = std::chrono::duration<double>(loop0_ - wall0).count();
    const StereoCameraSim::SparseCounts sparse = cameras_.sparseCounts();
    out_.sparse_regions = sparse.regions;
    out_.sparse_redrawn = sparse.redrawn;
    if (sc_.realistic) {
      // The report's first and last frames, drawn whole as they were captured (the same seeds and poses).
      const auto whole = [&](const std::optional<Exposed>& e, vpImage<unsigned char>& image1, vpImage<unsigned char>& image2) {
        if (!e) return;
        StereoCameraSim::Frame f;
        f.whole1 = f.whole2 = false;
        cameras_.drawWhole(e->x, e->frame, e->occluded, sc_.motion_blur, f);
        image1 = f.image1;
        image2 = f.image2;
      };
      if (!(observer_ && observer_->wantsImages())) whole(first_exposure_, out_.first1, out_.first2);
      whole(last_exposure_, out_.last1, out_.last2);
    }
    for (StepLog& l : out_.log) {
      if (l.qdot.size() == 0) l.qdot = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(sc_.robot.dof()));
    }
    out_.arm = arm_.record();
    out_.iterations = static_cast<int>(out_.log.size());
    out_.sim_time_s = stop_ ? out_.iterations * sc_.dt_s : end_s_;
    if (out_.moving) out_.tracking = trackingFigures(sc_, out_);
    return std::move(out_);
  }

  // (In the order that packs them: clang-analyzer's optin.performance.Padding.)
  StereoCameraSim cameras_;
  LoopController controller_;
  const Scenario& sc_;
  const std::function<void(int, int)>& progress_;
  SimulationObserver* observer_;
  const LoopTiming& timing_;
  const double frame_dt_, control_dt_;
  const double end_s_;
  Clock::time_point loop0_;
  double t_ = 0;  // the arm is integrated up to t_
  long tick_ = 0;
  std::optional<Clock::time_point> last_open_;
  SimulatedArm arm_;
  std::deque<Pending> poses_;
  std::deque<std::pair<double, Eigen::VectorXd>> commands_;
  std::deque<int> awaiting_;  // frames whose pose reached the controller and no command used yet
  std::optional<Open> open_;
  std::optional<Exposed> first_exposure_, last_exposure_;  // the report's frames, drawn whole after the run
  SimulationResult out_;
  StereoPoseEstimator estimator_;
  CameraHeads heads_;
  const int frames_;
  int next_frame_ = 0;
  bool stop_ = false;
};
}  // namespace

SimulationResult runSimulation(const Scenario& sc, const std::function<void(int, int)>& progress, SimulationObserver* observer) {
  const auto wall0 = Clock::now();
  SimulationLoop loop(sc, progress, observer);
  return loop.run(wall0);
}

}  // namespace asv
