// SPDX-License-Identifier: GPL-2.0-or-later
// ControllerNode (node.h): PBVS on the estimated pose, the arm's joint commands and the cameras' gaze.
#include "messaging/node.h"

#include <algorithm>
#include <cmath>

#include "geometry/error.h"

namespace asv::msg {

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
