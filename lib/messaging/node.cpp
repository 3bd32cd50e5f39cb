// SPDX-License-Identifier: GPL-2.0-or-later
#include "messaging/node.h"

#include <sys/select.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>

#include "geometry/error.h"
#include "messaging/lcm_url.h"

namespace asv::msg {

std::string receiveUrl(const std::string& url) {
  const LcmUrl u = parseLcmUrl(url);
  if (u.scheme != "udpm") return u.url;
  std::string out = u.url;
  const auto add = [&](const std::string& kv) { out += (out.find('?') == std::string::npos ? "?" : "&") + kv; };
  if (!u.hasOption("recv_buf_size")) add("recv_buf_size=4194304");
  if (!u.hasOption("ttl")) add("ttl=0");
  return out;
}

std::unique_ptr<lcm::LCM> openLcm(const std::string& url) {
  auto lcm = std::make_unique<lcm::LCM>(receiveUrl(url));
  if (!lcm->good()) throw InputError("LCM URL '" + url + "': LCM cannot open it");
  return lcm;
}

namespace {
std::atomic<std::int64_t> g_clock_offset_us{0};
}  // namespace

void setClockOffset(std::int64_t offset_us) { g_clock_offset_us.store(offset_us); }
std::int64_t clockOffset() { return g_clock_offset_us.load(); }

std::int64_t wallMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count() + clockOffset();
}

namespace {
// A stamp's age now on this node's clock, as the latency_us fields carry it (0..kMaxLatencyUs).
std::int64_t latencySince(std::int64_t stamp_us) { return std::clamp<std::int64_t>(wallMicros() - stamp_us, 0, kMaxLatencyUs); }
}  // namespace

Node::~Node() {
  // The subscriptions point into this node: LCM must not call them once it is gone.
  for (const auto& s : subscriptions_) {
    if (s->subscription) lcm_.unsubscribe(s->subscription);
  }
}

bool SeqFilter::accept(std::int64_t seq) {
  if (!have_ || seq > last_) {
    if (have_) {
      // seq > last_: their difference, exact in unsigned arithmetic even where int64 would overflow.
      const std::uint64_t gap = static_cast<std::uint64_t>(seq) - static_cast<std::uint64_t>(last_) - 1;
      if (gap <= static_cast<std::uint64_t>(kMaxGap)) lost_ += static_cast<std::int64_t>(gap);
    }
    have_ = true;
    last_ = seq;
    behind_run_ = 0;
    return true;
  }
  behind_run_ = behind_run_ > 0 && seq > behind_last_ ? behind_run_ + 1 : 1;
  behind_last_ = seq;
  if (behind_run_ < 3) return false;
  last_ = seq;  // a restarted publisher
  behind_run_ = 0;
  return true;
}

namespace {
// Waits up to timeout_us for a message and handles it: 1 if one was handled, 0 if none came, -1 on
// an LCM failure. select() on LCM's descriptor gives microsecond waits (handleTimeout has ms).
int handleWithin(lcm::LCM& lcm, std::int64_t timeout_us) {
  const int fd = lcm.getFileno();
  if (fd < 0) return lcm.handleTimeout(static_cast<int>((timeout_us + 999) / 1000));
  fd_set fds;
  FD_ZERO(&fds);
  FD_SET(fd, &fds);
  timeval tv{static_cast<time_t>(timeout_us / 1000000), static_cast<suseconds_t>(timeout_us % 1000000)};
  const int r = select(fd + 1, &fds, nullptr, nullptr, &tv);
  if (r < 0) return errno == EINTR ? 0 : -1;
  if (r == 0) return 0;
  return lcm.handle() == 0 ? 1 : -1;
}
}  // namespace

bool spin(lcm::LCM& lcm, const std::vector<Node*>& nodes, const std::atomic<bool>& stop, std::int64_t until_us) {
  std::vector<std::int64_t> next(nodes.size(), 0);
  while (!stop.load()) {
    std::int64_t now = wallMicros();
    if (now >= until_us) return true;
    std::int64_t wake = until_us;
    for (std::int64_t n : next) wake = std::min(wake, n);
    const int rc = handleWithin(lcm, std::clamp<std::int64_t>(wake - now, 0, 50000));
    if (rc < 0) return false;
    // Drain what is queued (bounded, so a flood cannot starve the periodic work), then tick.
    for (int i = 0; rc > 0 && i < 1000; ++i) {
      const int r = handleWithin(lcm, 0);
      if (r < 0) return false;
      if (r == 0) break;
    }
    now = wallMicros();
    for (std::size_t k = 0; k < nodes.size(); ++k) next[k] = nodes[k]->tick(now);
  }
  return true;
}

namespace {
// Positions q of `joints` within their limits widened by `slack` (rad); else asv::InputError naming
// position `where(i)` and `whose` limits.
void checkWithinLimits(const Eigen::VectorXd& q, const std::vector<ScrewJoint>& joints, double slack,
                       const std::function<std::string(std::size_t)>& where, const char* whose) {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const JointLimits& l = joints[i].limits;
    const double v = q[static_cast<Eigen::Index>(i)];
    if (v < l.position_min - slack || v > l.position_max + slack) {
      throw InputError("joint_state_t.position" + where(i) + ": " + std::to_string(v) + " rad, outside " + whose + " limits [" +
                       std::to_string(l.position_min) + ", " + std::to_string(l.position_max) + "]");
    }
  }
}

// A measured joint state outside the robot's position limits is not one this robot can be in.
JointState checkedState(const asv::joint_state_t& m, const ScrewChain& robot) {
  JointState s = fromMessage(m, robot.dof());
  checkWithinLimits(s.q, robot.joints(), 1e-6, [](std::size_t i) { return "[" + std::to_string(i) + "]"; }, "the robot's");
  return s;
}
}  // namespace

void Node::followJointState(const ScrewChain& robot, std::optional<Eigen::VectorXd>& q) {
  followJointState(robot, [&q](const JointState& s, std::int64_t) { q = s.q; });
}

void Node::followJointState(const ScrewChain& robot, const std::function<void(const JointState&, std::int64_t)>& on_state) {
  subscribe<asv::joint_state_t>(ch_.joint_state, [this, &robot, on_state](const asv::joint_state_t& m, std::int64_t recv) {
    const JointState s = checkedState(m, robot);
    if (!joint_states_.accept(s.seq)) {
      ++counters_.stale;
      return;
    }
    on_state(s, recv);
  }, 1000);
}

bool JointHistory::at(std::int64_t utime, Eigen::VectorXd& q) const {
  if (states_.empty() || utime < states_.front().first || utime > states_.back().first + kMaxExtrapolationUs) return false;
  if (utime >= states_.back().first) {
    q = states_.back().second;
    return true;
  }
  // The two states around utime, linearly between them (1 ms apart at the robot's rate).
  const auto after = std::lower_bound(states_.begin(), states_.end(), utime, [](const auto& e, std::int64_t t) { return e.first < t; });
  if (after->first == utime || after == states_.begin()) {
    q = after->second;
    return true;
  }
  const auto before = std::prev(after);
  const double s = static_cast<double>(utime - before->first) / static_cast<double>(after->first - before->first);
  q = (1.0 - s) * before->second + s * after->second;
  return true;
}

void JointHistory::add(std::int64_t utime, const Eigen::VectorXd& q) {
  if (!states_.empty() && utime <= states_.back().first) return;  // a robot clock that did not advance: keep the first
  states_.emplace_back(utime, q);
  while (states_.size() > 2 && states_.back().first - states_.front().first > kSpanUs) states_.pop_front();
}

void CameraJointReadings::add(std::int64_t seq, const Eigen::VectorXd& reading) {
  readings_.emplace_back(seq, reading);
  while (readings_.size() > kKept) readings_.pop_front();
}

const Eigen::VectorXd* CameraJointReadings::find(std::int64_t seq) const {
  for (auto it = readings_.rbegin(); it != readings_.rend(); ++it) {
    if (it->first == seq) return &it->second;
  }
  return nullptr;
}

namespace {
constexpr std::int64_t kHeadWatchdogUs = 100000;  // the camera heads stop 100 ms after the last command

void checkCameraJointCount(std::int32_t n, const CameraJointLayout& layout, const char* type) {
  if (n != static_cast<std::int32_t>(layout.dof())) {
    throw InputError(std::string(type) + ".num_joints: " + std::to_string(n) + " on a camera-joint channel, the cameras have " +
                     std::to_string(layout.dof()) + " joints (camera 1: " + std::to_string(layout.n1) + ", camera 2: " + std::to_string(layout.n2) + ")");
  }
}

// A camera-joint reading (joint_state_t on camera_joint_state), checked against the joints' count and
// their position limits (a reading holds a zero offset and noise: 0.1 rad of slack).
JointState checkedHeadState(const asv::joint_state_t& m, const ActiveCameras& a, const CameraJointLayout& layout) {
  checkCameraJointCount(m.num_joints, layout, "joint_state_t");
  JointState s = fromMessage(m, layout.dof());
  for (int c = 1; c <= 2; ++c) {
    checkWithinLimits(layout.of(s.q, c), a.truth(c).joints(), 0.1,
                      [c](std::size_t i) { return " (camera " + std::to_string(c) + ", joint " + std::to_string(i + 1) + ")"; }, "the joint's");
  }
  return s;
}

}  // namespace

void Node::followCameraJoints(const Scenario& sc, BelievedHeads& heads, const std::function<void()>& on_reading) {
  heads.layout = sc.active->layout();
  for (int k = 0; k < 2; ++k) heads.believed[k].emplace(sc.active->model(k + 1, k == 0 ? sc.eMc1 : sc.eMc2));
  const std::shared_ptr<const ActiveCameras> active = sc.active;
  subscribe<asv::joint_state_t>(ch_.camera_joint_state, [this, active, &heads, on_reading](const asv::joint_state_t& m, std::int64_t) {
    const JointState s = checkedHeadState(m, *active, heads.layout);
    if (!heads.seq.accept(s.seq)) {
      ++counters_.stale;
      return;
    }
    heads.readings.add(s.seq, s.q);
    if (on_reading) on_reading();
  }, 300);
}

// ---- robot -----------------------------------------------------------------------------------

RobotNode::RobotNode(lcm::LCM& lcm, Channels ch, const Scenario& scenario, double rate_hz, double watchdog_s)
    : Node(lcm, std::move(ch)), sc_(scenario), arm_(sc_.robot, sc_.q0) {
  if (!(rate_hz >= 1 && rate_hz <= 10000)) throw InputError("robot node: --rate " + std::to_string(rate_hz) + " Hz, expected 1..10000");
  if (!(watchdog_s > 0 && watchdog_s <= 10)) throw InputError("robot node: watchdog " + std::to_string(watchdog_s) + " s, expected (0, 10]");
  period_us_ = static_cast<std::int64_t>(std::llround(1e6 / rate_hz));
  watchdog_us_ = static_cast<std::int64_t>(std::llround(watchdog_s * 1e6));
  subscribe<asv::joint_command_t>(ch_.joint_command, [this](const asv::joint_command_t& m, std::int64_t recv) {
    const JointCommand c = fromMessage(m, sc_.robot.dof());
    if (!commands_.accept(c.seq)) {
      ++counters_.stale;
      return;
    }
    arm_.command(c.qdot);
    last_command_recv_ = recv;
    stopped_ = false;
  }, 300);
}

std::int64_t RobotNode::tick(std::int64_t now) {
  if (last_tick_ == 0) last_tick_ = next_publish_ = now;
  if (now - last_command_recv_ > watchdog_us_) {
    arm_.stop();
    stopped_ = true;
  }
  arm_.step(static_cast<double>(now - last_tick_) * 1e-6);
  last_tick_ = now;
  if (now >= next_publish_) {
    JointState s;
    s.utime = now;
    s.seq = seq_++;
    s.q = arm_.q();
    s.qdot = arm_.qdot();
    s.stopped = stopped_;
    publish(ch_.joint_state, toMessage(s));
    next_publish_ += period_us_;
    if (next_publish_ <= now) next_publish_ = now + period_us_;
  }
  std::int64_t wake = next_publish_;
  const std::int64_t watchdog_at = last_command_recv_ + watchdog_us_ + 1;
  if (watchdog_at > now) wake = std::min(wake, watchdog_at);
  return wake;
}

// ---- cameras ---------------------------------------------------------------------------------

CamerasNode::CamerasNode(lcm::LCM& lcm, Channels ch, const Scenario& scenario, bool images)
    : Node(lcm, std::move(ch)), sc_(scenario), cameras_(sc_.scene()), images_(images) {
  period_us_ = static_cast<std::int64_t>(std::llround(sc_.dt_s * 1e6));
  cameras_.warmUp(sc_.robot.forwardKinematics(sc_.q0));
  cameras_.setWholeFrames(images_);  // published images are whole; else only what is detected is drawn
  followJointState(sc_.robot, q_);
  if (!sc_.active) return;
  const ActiveCameras& a = *sc_.active;
  heads_layout_ = a.layout();
  encoder_rng_.seed(a.seed);
  for (int k = 0; k < 2; ++k) {
    if (a.truth(k + 1).chain()) heads_[k].emplace(*a.truth(k + 1).chain(), a.theta0[k]);
  }
  subscribe<asv::joint_command_t>(ch_.camera_joint_command, [this](const asv::joint_command_t& m, std::int64_t recv) {
    checkCameraJointCount(m.num_joints, heads_layout_, "joint_command_t");
    const JointCommand c = fromMessage(m, heads_layout_.dof());
    if (!head_commands_.accept(c.seq)) {
      ++counters_.stale;
      return;
    }
    stepHeads(recv);  // the old rates up to now
    for (int k = 0; k < 2; ++k) {
      if (heads_[k]) heads_[k]->command(heads_layout_.of(c.qdot, k + 1));
    }
    last_head_command_recv_ = recv;
    heads_stopped_ = false;
  }, 300);
}

void CamerasNode::stepHeads(std::int64_t now) {
  if (last_head_step_ == 0) last_head_step_ = now;
  const auto step = [&](std::int64_t to) {
    if (to <= last_head_step_) return;
    for (auto& h : heads_) {
      if (h) h->step(static_cast<double>(to - last_head_step_) * 1e-6);
    }
    last_head_step_ = to;
  };
  const std::int64_t expiry = last_head_command_recv_ + kHeadWatchdogUs;
  if (!heads_stopped_ && now > expiry) {
    step(expiry);
    for (auto& h : heads_) {
      if (h) h->stop();
    }
    heads_stopped_ = true;
  }
  step(now);
}

std::int64_t CamerasNode::tick(std::int64_t now) {
  if (sc_.active) stepHeads(now);
  if (next_frame_ == 0) next_frame_ = now;
  if (now < next_frame_) return next_frame_;
  if (!q_) {
    next_frame_ = now + period_us_;
    return next_frame_;
  }
  const std::int64_t seq = seq_++;
  const bool occluded = seq >= sc_.occlusion_start && seq < sc_.occlusion_end;
  // The world (the joints, the moving target on this node's clock, which starts at its first frame)
  // is sampled now.
  if (world_start_ == INT64_MIN) world_start_ = now;
  const double t = static_cast<double>(now - world_start_) * 1e-6;
  const Pose rMe = sc_.robot.forwardKinematics(*q_);
  StereoCameraSim::Exposure x{rMe, rMe, sc_.rMoAt(t), sc_.rMoAt(t + sc_.timing.exposure_s)};
  x.t_open_s = t;
  // Active cameras: the heads' TRUE joints now (they move little in an exposure), and their
  // encoders read at the capture.
  Eigen::VectorXd reading[2];
  if (sc_.active) {
    const ActiveCameras& a = *sc_.active;
    Eigen::VectorXd theta[2];
    for (int k = 0; k < 2; ++k) {
      if (heads_[k]) {
        theta[k] = heads_[k]->q();
        reading[k] = a.encoders[k].read(theta[k], encoder_rng_);
      }
    }
    x.eMc1_true = a.true1.eMc(theta[0]);
    x.eMc2_true = a.true2.eMc(theta[1]);
  }
  const StereoCameraSim::Frame f = cameras_.capture(x, seq, occluded, sc_.motion_blur);
  // The frame's stamp. A moving target: the instant the world was sampled, which the estimator pairs
  // with the joints of that instant to place the pose in {R}. A still one: when the image exists
  // (sampled, then rendered: the simulated exposure and read-out), so that the controller's
  // staleness limit (two camera periods) counts from the image, however slow the renderer is.
  const std::int64_t captured = sc_.moving() ? now : now + static_cast<std::int64_t>(f.render_s * 1e6);
  if (images_) {
    publish(ch_.image1, toMessage(captured, seq, 1, f.image1));
    publish(ch_.image2, toMessage(captured, seq, 2, f.image2));
  }
  // The stamp's age at publication, on this node's clock: what a receiver on another host adds to
  // its own (now - reception) instead of comparing this stamp with its clock.
  const std::int64_t latency = latencySince(captured);
  if (sc_.active) {
    // Before the features: the estimator has the frame's rig when its features come.
    JointState s;
    s.utime = captured;
    s.seq = seq;
    s.q = heads_layout_.join(reading[0], reading[1]);
    s.qdot = heads_layout_.join(heads_[0] ? heads_[0]->qdot() : Eigen::VectorXd(), heads_[1] ? heads_[1]->qdot() : Eigen::VectorXd());
    s.stopped = heads_stopped_;
    publish(ch_.camera_joint_state, toMessage(s));
  }
  publish(ch_.features1, toMessage(captured, latency, f.features1));
  publish(ch_.features2, toMessage(captured, latency, f.features2));
  // The TRUE pose of the servoed frame: camera 1 (fixed rig) or the hand (active cameras).
  PoseMessage truth;
  truth.utime = captured;
  truth.seq = seq;
  truth.parent = sc_.active ? "e" : "c1";
  truth.child = "o_true";
  truth.estimate.c1Mo = sc_.active ? *x.eMc1_true * f.c1Mo_true : f.c1Mo_true;
  truth.estimate.cameras = 2;
  publish(ch_.truth, toMessage(truth));
  cameras_.reacquire(f);  // after the features are out: not on the loop's critical path
  next_frame_ += period_us_;
  const std::int64_t done = wallMicros();
  if (next_frame_ <= done) {  // could not keep the camera rate: skip, do not bunch frames
    ++late_;
    next_frame_ = done + period_us_;
  }
  return next_frame_;
}

// ---- estimator -------------------------------------------------------------------------------

EstimatorNode::EstimatorNode(lcm::LCM& lcm, Channels ch, const Scenario& sc)
    : Node(lcm, std::move(ch)), sc_(sc), estimator_(sc.makeEstimator()) {
  estimator_.warmUp(sc.cdMo);  // the first real frame without the cold-start cost
  if (sc_.active) {
    followCameraJoints(sc_, heads_, [this] { tryEstimate(); });
  }
  if (sc_.moving()) {
    // the servoed frame: camera 1, or the hand (active cameras; as Scenario::makeTrackingController)
    tracker_.emplace(sc_.robot, sc_.active ? Pose() : sc_.eMc1, sc_.servoGoal(), sc_.pbvs, sc_.tracking, sc_.converged_translation_mm,
                     sc_.converged_rotation_deg);
    // Keyed by reception (this node's clock), not by the robot's stamps (another host's clock).
    followJointState(sc_.robot, [this](const JointState& s, std::int64_t recv) { joints_.add(recv, s.q); });
  }
  subscribe<asv::image_features_t>(ch_.features1, [this](const asv::image_features_t& m, std::int64_t recv) { onFeatures(0, m, recv); }, 300);
  subscribe<asv::image_features_t>(ch_.features2, [this](const asv::image_features_t& m, std::int64_t recv) { onFeatures(1, m, recv); }, 300);
}

void EstimatorNode::onFeatures(int slot, const asv::image_features_t& m, std::int64_t recv) {
  CameraFeatures f = fromMessage(m);
  if (f.camera != slot + 1) {
    throw InputError("image_features_t.camera: " + std::to_string(f.camera) + " on camera " + std::to_string(slot + 1) + "'s channel");
  }
  if (!frames_[slot].accept(f.frame)) {
    ++counters_.stale;
    return;
  }
  if (pending_[slot]) ++unpaired_;  // its partner never came
  pending_[slot] = Pending{std::move(f), m.utime, recv - m.latency_us};
  const int other = 1 - slot;
  if (pending_[other] && pending_[other]->f.frame != pending_[slot]->f.frame && pending_[other]->utime <= pending_[slot]->utime) {
    ++unpaired_;
    pending_[other].reset();
  }
  tryEstimate();
}

void EstimatorNode::tryEstimate() {
  if (!pending_[0] || !pending_[1] || pending_[0]->f.frame != pending_[1]->f.frame) return;
  PoseMessage p;
  p.utime = std::min(pending_[0]->utime, pending_[1]->utime);
  p.seq = pending_[0]->f.frame;
  p.parent = "c1";
  p.child = "o";
  if (sc_.active) {
    // The frame's rig from its own camera-joint reading; not in yet: wait for it.
    const Eigen::VectorXd* reading = heads_.readings.find(p.seq);
    if (!reading) return;
    Pose eMc[2];
    for (int k = 0; k < 2; ++k) eMc[k] = heads_.believed[k]->eMc(sc_.active->believed(k + 1, heads_.layout.of(*reading, k + 1)));
    estimator_.setRig(eMc[0], eMc[1]);
    p.estimate = estimator_.estimate(&pending_[0]->f, mono_ ? nullptr : &pending_[1]->f);
    if (p.estimate.c1Mo) p.estimate.c1Mo = eMc[0] * *p.estimate.c1Mo;  // the hand is the servoed frame
    p.parent = "e";
  } else {
    p.estimate = estimator_.estimate(&pending_[0]->f, mono_ ? nullptr : &pending_[1]->f);
  }
  if (p.estimate.c1Mo && p.estimate.cameras == 2) ++stereo_poses_;
  const std::int64_t capture = std::min(pending_[0]->capture_us, pending_[1]->capture_us);
  p.latency_us = latencySince(capture);
  publish(ch_.target_pose, toMessage(p));
  ++poses_;
  if (tracker_) publishTargetState(p, capture);
  pending_[0].reset();
  pending_[1].reset();
}

void EstimatorNode::publishTargetState(const PoseMessage& p, std::int64_t capture_us) {
  // The capture and the joints, both on this node's clock.
  Eigen::VectorXd q;
  if (!joints_.at(capture_us, q)) {
    ++no_joints_;  // no joint state around the capture: the pose cannot be placed in {R}
    return;
  }
  tracker_->measurement(static_cast<double>(capture_us) * 1e-6, q, p.estimate);
  TargetStateMessage s;
  s.utime = capture_us;
  s.seq = p.seq;
  s.valid = tracker_->filter().initialized();
  s.seen = s.valid && p.estimate.c1Mo.has_value();
  s.cameras = s.seen ? p.estimate.cameras : 0;
  if (s.valid) {
    s.state = tracker_->filter().state();
    s.utime = static_cast<std::int64_t>(std::llround(s.state.t * 1e6));  // the newest measurement's instant
  }
  s.latency_us = latencySince(s.utime);
  publish(ch_.target_state, toMessage(s));
}

// ---- controller ------------------------------------------------------------------------------

ControllerNode::ControllerNode(lcm::LCM& lcm, Channels ch, const Scenario& scenario)
    : Node(lcm, std::move(ch)),
      sc_(scenario),
      controller_(sc_.makeController()) {
  period_us_ = static_cast<std::int64_t>(std::llround(sc_.dt_s * 1e6));
  {  // one step of a throwaway controller: the first real pose without the cold-start cost
    ServoController warm = sc_.makeController();
    TargetEstimate e;
    e.c1Mo = Pose(sc_.cdMo.q, sc_.cdMo.t + Eigen::Vector3d(0.01, 0.0, 0.02));
    e.cameras = 2;
    warm.step(e, sc_.q0, sc_.dt_s);
  }
  followJointState(sc_.robot, [this](const JointState& s, std::int64_t) {
    q_ = s.q;
    qdot_ = s.qdot;
  });
  const char* servoed = sc_.active ? "e" : "c1";
  if (sc_.active) {
    followCameraJoints(sc_, heads_);
  }
  if (sc_.moving()) {
    // A moving target: the tracking law on the estimator's target state, at 1 kHz between frames.
    // the servoed frame: camera 1, or the hand (active cameras; as Scenario::makeTrackingController)
    tracker_.emplace(sc_.robot, sc_.active ? Pose() : sc_.eMc1, sc_.servoGoal(), sc_.pbvs, sc_.tracking, sc_.converged_translation_mm,
                     sc_.converged_rotation_deg);
    if (sc_.active) {
      // The gaze acts on each frame's pose (the arm's law on the target state).
      subscribe<asv::pose_t>(ch_.target_pose, [this](const asv::pose_t& m, std::int64_t recv) {
        PoseMessage p = fromMessage(m);
        if (p.parent != "e" || p.child != "o") {
          throw InputError("pose_t frames '" + p.parent + "' -> '" + p.child + "', expected the hand's target pose e -> o (active cameras)");
        }
        if (!poses_.accept(p.seq)) {
          ++counters_.stale;
          return;
        }
        gaze_pending_ = std::move(p);
        gaze_pending_recv_ = recv;
      }, 300);
    }
    subscribe<asv::target_state_t>(ch_.target_state, [this](const asv::target_state_t& m, std::int64_t recv) {
      TargetStateMessage s = fromMessage(m);
      if (!states_.accept(s.seq)) {
        ++counters_.stale;
        return;
      }
      if (!s.valid) return;  // the target was never seen: nothing to follow yet
      // The state's instant on this node's clock: its age at publication before its reception here.
      last_state_capture_ = recv - s.latency_us;
      s.state.t = static_cast<double>(last_state_capture_) * 1e-6;
      tracker_->assign(s.state, s.seen, s.cameras);
      last_state_recv_ = recv;
      last_state_utime_ = s.utime;
      new_state_ = true;
    }, 300);
    return;
  }
  subscribe<asv::pose_t>(ch_.target_pose, [this, servoed](const asv::pose_t& m, std::int64_t recv) {
    PoseMessage p = fromMessage(m);
    if (p.parent != servoed || p.child != "o") {
      throw InputError("pose_t frames '" + p.parent + "' -> '" + p.child + "', expected the target pose " + servoed + " -> o" +
                       (sc_.active ? " (active cameras: the hand's)" : ""));
    }
    if (!poses_.accept(p.seq)) {
      ++counters_.stale;
      return;
    }
    pending_ = std::move(p);  // only the newest is acted on
    pending_recv_ = recv;
  }, 300);
}

void ControllerNode::act(std::int64_t now, const ServoController::Output& out, std::int64_t pose_utime, std::int64_t pose_age_us,
                         bool status_too) {
  converged_ = converged_ || out.converged;
  JointCommand c;
  c.utime = now;
  c.seq = seq_;
  c.pose_utime = pose_utime;
  c.qdot = out.qdot;
  publish(ch_.joint_command, toMessage(c));
  ++seq_;
  last_action_ = now;
  if (!status_too) return;
  const NodeCounters& k = counters_;
  ServoStatus status;
  status.utime = now;
  status.seq = seq_ - 1;
  status.pose_utime = pose_utime;
  status.pose_age_us = pose_age_us;
  status.out = out;
  status.iterations = tracker_ ? tracker_->iterations() : controller_.iterations();
  status.stale_poses = static_cast<int>(stale_poses_ + k.stale);
  status.decode_errors = static_cast<int>(k.decode_errors + k.invalid);
  const auto clampInt = [](std::int64_t n) { return static_cast<int>(std::min<std::int64_t>(n, INT32_MAX)); };
  status.lost_poses = clampInt(tracker_ ? states_.lost() : poses_.lost());
  status.lost_joint_states = clampInt(lostJointStates());
  publish(ch_.servo_status, toMessage(status));
}

void ControllerNode::gaze(std::int64_t now, const std::optional<PoseMessage>& p) {
  if (!sc_.active) return;
  const ActiveCameras& a = *sc_.active;
  Eigen::VectorXd rates[2] = {Eigen::VectorXd::Zero(static_cast<Eigen::Index>(heads_.layout.n1)),
                              Eigen::VectorXd::Zero(static_cast<Eigen::Index>(heads_.layout.n2))};
  const Eigen::VectorXd* current = heads_.readings.newest();
  if (a.gaze_enabled && p && p->estimate.c1Mo && current && q_) {
    // As the in-process loop: the tag where this pose puts it, in each camera at the frame's
    // joints; the rates from the newest reading, the hand's own motion fed forward.
    const Eigen::VectorXd* at_capture = heads_.readings.find(p->seq);
    if (!at_capture) at_capture = current;
    Eigen::Matrix<double, 6, 1> v_e = Eigen::Matrix<double, 6, 1>::Zero();
    if (qdot_.size() == q_->size()) v_e = sc_.robot.jacobianTool(*q_) * qdot_;
    for (int c = 0; c < 2; ++c) {
      if (heads_.believed[c]->dof() == 0) continue;
      const CameraMount& mount = *heads_.believed[c];
      const Pose eMc = mount.eMc(a.believed(c + 1, heads_.layout.of(*at_capture, c + 1)));
      const Eigen::Vector3d cP = (eMc.inverse() * *p->estimate.c1Mo).t;  // the pose holds eMo
      rates[c] = gazeStep(mount, eMc, a.believed(c + 1, heads_.layout.of(*current, c + 1)), cP, v_e, a.gaze, sc_.dt_s);
    }
  }
  JointCommand c;
  c.utime = now;
  c.seq = head_seq_++;
  c.pose_utime = p ? p->utime : 0;
  c.qdot = heads_.layout.join(rates[0], rates[1]);
  publish(ch_.camera_joint_command, toMessage(c));
  last_gaze_ = now;
}

std::int64_t ControllerNode::tickTracking(std::int64_t now) {
  constexpr std::int64_t kControlPeriodUs = 1000;  // the arm's rate
  if (sc_.active) {
    if (gaze_pending_) {
      const std::optional<PoseMessage> p = std::move(gaze_pending_);
      gaze_pending_.reset();
      const bool fresh = p->latency_us + (now - gaze_pending_recv_) <= 2 * period_us_;
      gaze(now, fresh ? p : std::nullopt);
    } else if (now - last_gaze_ > 2 * period_us_) {
      gaze(now, std::nullopt);  // no pose: the cameras hold
    }
  }
  if (!q_ || last_state_recv_ == INT64_MIN) {
    // Nothing to follow yet: hold the arm, said as often as PBVS says it.
    if (now - last_action_ > 2 * period_us_) act(now, controller_.hold(ServoState::TargetLost), 0, -1);
    return now + kControlPeriodUs;
  }
  // The estimator's stream stopped (or the target is unseen): the prediction fades, then stops.
  if (now - last_state_recv_ > 2 * period_us_) tracker_->unseen();
  const ServoController::Output out = tracker_->command(static_cast<double>(now) * 1e-6, *q_, kControlPeriodUs * 1e-6);
  act(now, out, last_state_utime_, now - last_state_capture_, new_state_ || now - last_status_ >= period_us_);
  if (new_state_ || now - last_status_ >= period_us_) last_status_ = now;
  new_state_ = false;
  return now + kControlPeriodUs;
}

std::int64_t ControllerNode::tick(std::int64_t now) {
  if (last_action_ == 0) last_action_ = now;
  if (tracker_) return tickTracking(now);
  if (pending_) {
    const PoseMessage p = std::move(*pending_);
    pending_.reset();
    // Its age from the hops' latencies and its time here: no other host's clock is read.
    const std::int64_t age = p.latency_us + (now - pending_recv_);
    if (age > 2 * period_us_) {
      ++stale_poses_;
      act(now, controller_.hold(ServoState::StalePose), p.utime, age);
      gaze(now, std::nullopt);
    } else if (!q_) {
      act(now, controller_.hold(ServoState::TargetLost), p.utime, age);
      gaze(now, std::nullopt);
    } else {
      act(now, controller_.step(p.estimate, *q_, sc_.dt_s), p.utime, age);
      gaze(now, p);
    }
  } else if (now - last_action_ > 2 * period_us_) {
    act(now, controller_.hold(ServoState::StalePose), 0, -1);  // no pose at all: hold the arm
    gaze(now, std::nullopt);
  }
  return last_action_ + 2 * period_us_ + 1;
}

std::unique_ptr<Node> makeNode(const std::string& kind, lcm::LCM& lcm, const Channels& ch, const Scenario& scenario, double robot_rate_hz,
                               bool images) {
  if (kind == "robot") return std::make_unique<RobotNode>(lcm, ch, scenario, robot_rate_hz);
  if (kind == "cameras") return std::make_unique<CamerasNode>(lcm, ch, scenario, images);
  if (kind == "estimator") return std::make_unique<EstimatorNode>(lcm, ch, scenario);
  if (kind == "controller") return std::make_unique<ControllerNode>(lcm, ch, scenario);
  throw InputError("node '" + kind + "': expected robot, cameras, estimator or controller");
}

}  // namespace asv::msg
