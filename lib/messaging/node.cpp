// SPDX-License-Identifier: GPL-2.0-or-later
// What the four nodes share (node.h): the LCM connection, the clock, spin(), sequence filters and the
// checked joint-state subscriptions. Each node is in a file of its own: robot_node.cpp,
// cameras_node.cpp, estimator_node.cpp, controller_node.cpp.
#include "messaging/node.h"

#include <sys/select.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>

#include "geometry/error.h"
#include "messaging/lcm_url.h"
#include "messaging/node_detail.h"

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

namespace detail {
std::int64_t latencySince(std::int64_t stamp_us) { return std::clamp<std::int64_t>(wallMicros() - stamp_us, 0, kMaxLatencyUs); }

void checkCameraJointCount(std::int32_t n, const CameraJointLayout& layout, const char* type) {
  if (n != static_cast<std::int32_t>(layout.dof())) {
    throw InputError(std::string(type) + ".num_joints: " + std::to_string(n) + " on a camera-joint channel, the cameras have " +
                     std::to_string(layout.dof()) + " joints (camera 1: " + std::to_string(layout.n1) + ", camera 2: " + std::to_string(layout.n2) + ")");
  }
}
}  // namespace detail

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
    bool finished = false;
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      next[k] = nodes[k]->tick(now);
      finished = finished || nodes[k]->finished();
    }
    if (finished) return true;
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
// A camera-joint reading (joint_state_t on camera_joint_state), checked against the joints' count and
// their position limits (a reading holds a zero offset and noise: 0.1 rad of slack).
JointState checkedHeadState(const asv::joint_state_t& m, const ActiveCameras& a, const CameraJointLayout& layout) {
  detail::checkCameraJointCount(m.num_joints, layout, "joint_state_t");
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

}  // namespace asv::msg
