// SPDX-License-Identifier: GPL-2.0-or-later
// LCM nodes: each wraps one servo component (lib/servo/components.h), the same class the in-process
// simulator calls directly. Subscriptions are raw: every buffer goes through safeDecode() and the
// codec's validation, and a bad one is counted and dropped, never thrown out of handle() (LCM 1.3.1
// leaves the lcm_t broken when a typed handler throws). Messages whose seq does not increase are
// stale: ignored and counted.
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "geometry/error.h"
#include "messaging/channels.h"
#include "messaging/codec.h"
#include "messaging/wire.h"
#include "robot/simulated_arm.h"
#include "sim/active_scenario.h"
#include "sim/simulation.h"
#include "servo/tracking.h"

namespace asv::msg {

/// The URL as given (an empty one: $LCM_DEFAULT_URL, else LCM's default), except that a udpm://
/// URL without recv_buf_size gets 4 MiB (LCM's default buffer loses most fragmented camera frames)
/// and ttl=0 unless a ttl is given. Throws asv::InputError as parseLcmUrl does.
std::string receiveUrl(const std::string& url);

/// LCM opened on receiveUrl(url); throws asv::InputError naming the URL when LCM cannot open it.
std::unique_ptr<lcm::LCM> openLcm(const std::string& url);

/// A message stamped further than this ahead of its reception is refused as implausible (µs): the
/// hosts' clocks must agree within a second (NTP does far better); nothing else compares them.
constexpr std::int64_t kMaxClockSkewUs = 1000000;

/// Wall-clock microseconds since the Unix epoch (LCM's utime), plus this process's clock offset.
std::int64_t wallMicros();

/// Offsets this process's clock (wallMicros() and every reception time a node sees) by `offset_us`:
/// a test's stand-in for a host whose clock differs from the others' (network namespaces share one
/// clock). No node compares another host's stamps with its own clock, so a node works at any offset
/// (docs/messages.md, Across machines).
void setClockOffset(std::int64_t offset_us);
std::int64_t clockOffset();

struct NodeCounters {
  std::int64_t received = 0;       ///< buffers that reached a handler
  std::int64_t decode_errors = 0;  ///< rejected by safeDecode (size, counts, hash, truncation)
  std::int64_t invalid = 0;        ///< decoded but rejected by validation (NaN, wrong sizes, enums)
  std::int64_t stale = 0;          ///< out of order or repeated (seq), or too old to act on
  std::int64_t published = 0;
  std::string last_error;
};

/// Accepts a stream's sequence numbers while they increase; an older or repeated one is stale. Three
/// increasing numbers in a row below the newest mean the publisher restarted (or one forged number
/// jumped ahead): the filter follows them, so a stray message cannot block a stream for good.
/// The numbers skipped between two accepted ones are counted as lost (a jump of more than
/// kMaxGap is a restart or a forgery, not a loss, and is not counted).
class SeqFilter {
 public:
  static constexpr std::int64_t kMaxGap = 100000;
  bool accept(std::int64_t seq);
  std::int64_t lost() const { return lost_; }

 private:
  bool have_ = false;
  std::int64_t last_ = 0, behind_last_ = 0, lost_ = 0;
  int behind_run_ = 0;
};

/// The camera-joint readings of the last frames, by frame number (the cameras node publishes one
/// per frame, with the frame's seq): the estimator places each frame's rig with its own readings.
class CameraJointReadings {
 public:
  void add(std::int64_t seq, const Eigen::VectorXd& reading);
  /// The reading of frame `seq`, if it arrived and is among the last kKept.
  const Eigen::VectorXd* find(std::int64_t seq) const;
  const Eigen::VectorXd* newest() const { return readings_.empty() ? nullptr : &readings_.back().second; }

 private:
  static constexpr std::size_t kKept = 16;
  std::deque<std::pair<std::int64_t, Eigen::VectorXd>> readings_;
};

/// What the estimator and the controller know of active cameras: the layout of the camera-joint
/// messages (CameraJointLayout, docs/messages.md "Camera joints"), the mounts they
/// believe (on the calibrated eMci(0)), and the readings of the last frames.
struct BelievedHeads {
  CameraJointLayout layout;
  std::optional<CameraMount> believed[2];
  CameraJointReadings readings;
  SeqFilter seq;
};

class Node {
 public:
  Node(lcm::LCM& lcm, Channels channels) : lcm_(lcm), ch_(std::move(channels)) {}
  virtual ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;
  virtual const char* name() const = 0;
  /// Does the work due at now_us; called after every batch of messages and at the latest at the
  /// time it returns.
  virtual std::int64_t tick(std::int64_t now_us) = 0;
  /// True once the node has nothing more to do (a footage source at its end): spin() returns.
  virtual bool finished() const { return false; }
  const NodeCounters& counters() const { return counters_; }

 protected:
  template <class T>
  void subscribe(const std::string& channel, std::function<void(const T&, std::int64_t)> handler, int queue_capacity = 0) {
    auto sub = std::make_unique<RawSubscription>();
    sub->fn = [this, handler, channel](const lcm::ReceiveBuffer* rb) {
      ++counters_.received;
      T m;
      std::string why;
      if (!safeDecode(rb->data, rb->data_size, m, why)) {
        ++counters_.decode_errors;
        counters_.last_error = channel + ": " + why;
        return;
      }
      // A plausibility bound, not a freshness test: a stamp this far ahead of this host's clock is a
      // forged message or clocks set more than kMaxClockSkewUs apart. Freshness never compares them.
      if (m.utime > rb->recv_utime + clockOffset() + kMaxClockSkewUs) {  // every type of ours starts with utime
        ++counters_.invalid;
        counters_.last_error = channel + ": utime " + std::to_string(m.utime) + " is more than 1 s ahead of this host's clock (clocks not "
                               "synchronised, or a forged message)";
        return;
      }
      try {
        handler(m, rb->recv_utime + clockOffset());
      } catch (const std::exception& e) {
        ++counters_.invalid;
        counters_.last_error = channel + ": " + e.what();
      }
    };
    sub->subscription = lcm_.subscribe(channel, &RawSubscription::handle, sub.get());
    if (!sub->subscription) throw Error("LCM: cannot subscribe to " + channel);
    if (queue_capacity > 0) sub->subscription->setQueueCapacity(queue_capacity);
    subscriptions_.push_back(std::move(sub));
  }
  /// Keeps `q` at the newest joint state of `robot` on the joint_state channel (checked against its
  /// joint count and position limits; stale seq dropped and counted).
  void followJointState(const ScrewChain& robot, std::optional<Eigen::VectorXd>& q);
  /// The same, each accepted state handed to `on_state` with its reception time (this node's clock).
  void followJointState(const ScrewChain& robot, const std::function<void(const JointState&, std::int64_t)>& on_state);
  /// Active cameras: fills `heads` for the scenario and keeps its readings from camera_joint_state
  /// (checked against the joints' count and limits; stale seq dropped and counted), calling
  /// `on_reading` after each.
  void followCameraJoints(const Scenario& sc, BelievedHeads& heads, const std::function<void()>& on_reading = {});
  /// Joint states that never arrived (gaps in their seq) on the stream followJointState follows.
  std::int64_t lostJointStates() const { return joint_states_.lost(); }

  template <class T>
  void publish(const std::string& channel, const T& m) {
    if (lcm_.publish(channel, &m) == 0) ++counters_.published;
  }

  lcm::LCM& lcm_;
  Channels ch_;
  NodeCounters counters_;

 private:
  SeqFilter joint_states_;
  struct RawSubscription {
    std::function<void(const lcm::ReceiveBuffer*)> fn;
    lcm::Subscription* subscription = nullptr;
    void handle(const lcm::ReceiveBuffer* rb, const std::string&) { fn(rb); }
  };
  std::vector<std::unique_ptr<RawSubscription>> subscriptions_;
};

/// The joint states of the last half second, keyed by their reception on this node's clock: the
/// joints at any instant among them (linearly between the two around it), to place a frame captured
/// then (the capture on the same clock: reception - latency_us) in {R}.
class JointHistory {
 public:
  void add(std::int64_t utime, const Eigen::VectorXd& q);
  /// False when utime is before the oldest state kept or more than 5 ms after the newest.
  bool at(std::int64_t utime, Eigen::VectorXd& q) const;

 private:
  static constexpr std::int64_t kSpanUs = 500000, kMaxExtrapolationUs = 5000;
  std::deque<std::pair<std::int64_t, Eigen::VectorXd>> states_;
};

/// Runs the nodes on one LCM until `stop` is set or until_us passes. Returns false if LCM fails
/// (e.g. a file:// log reached its end).
bool spin(lcm::LCM& lcm, const std::vector<Node*>& nodes, const std::atomic<bool>& stop,
          std::int64_t until_us = INT64_MAX);

/// The arm: integrates the newest joint command in real time, publishes joint_state_t at `rate_hz`,
/// holds still (stopped = 1) when no command arrived for `watchdog_s`.
class RobotNode : public Node {
 public:
  RobotNode(lcm::LCM& lcm, Channels ch, const Scenario& scenario, double rate_hz = 1000.0, double watchdog_s = 0.1);
  const char* name() const override { return "robot"; }
  std::int64_t tick(std::int64_t now_us) override;
  const SimulatedArm& arm() const { return arm_; }

 private:
  Scenario sc_;
  SimulatedArm arm_;
  std::int64_t period_us_, watchdog_us_;
  SeqFilter commands_;
  std::int64_t last_tick_ = 0, next_publish_ = 0, last_command_recv_ = INT64_MIN / 2, seq_ = 0;
  bool stopped_ = true;
};

/// Both cameras: at the camera rate, render the tag at the newest joint state (TRUE rig), detect, and
/// publish image_features_t per camera (and image_t with `images`). Active cameras: the node also
/// simulates the camera heads (each camera's joints, as the robot node does the arm): it integrates
/// the newest camera_joint_command in real time (zero rates when none came for 100 ms), renders
/// each frame at the TRUE joint angles, and publishes the encoders' readings at the capture
/// (camera_joint_state, the frame's seq and stamp) before the frame's features.
class CamerasNode : public Node {
 public:
  CamerasNode(lcm::LCM& lcm, Channels ch, const Scenario& scenario, bool images = false);
  const char* name() const override { return "cameras"; }
  std::int64_t tick(std::int64_t now_us) override;
  std::int64_t frames() const { return seq_; }
  std::int64_t lateFrames() const { return late_; }
  /// Active cameras: camera `camera`'s TRUE joint angles now (empty for a fixed camera).
  Eigen::VectorXd cameraJoints(int camera) const {
    const std::optional<SimulatedArm>& h = heads_[camera == 1 ? 0 : 1];
    return h ? h->q() : Eigen::VectorXd();
  }

 private:
  Scenario sc_;
  StereoCameraSim cameras_;
  bool images_;
  std::int64_t period_us_, next_frame_ = 0, seq_ = 0, late_ = 0;
  std::int64_t world_start_ = INT64_MIN;  ///< the moving target's clock starts at the first frame
  std::optional<Eigen::VectorXd> q_;
  // Active cameras: the heads' TRUE joints, their encoders' noise, the command stream.
  void stepHeads(std::int64_t now);
  CameraJointLayout heads_layout_;
  std::optional<SimulatedArm> heads_[2];
  std::mt19937_64 encoder_rng_;
  SeqFilter head_commands_;
  std::int64_t last_head_step_ = 0, last_head_command_recv_ = INT64_MIN / 2;
  bool heads_stopped_ = true;
};

/// The stereo estimator (CALIBRATED rig): pairs the two cameras' features of a frame and publishes
/// the target pose c1Mo (pose_t, valid = 0 when the tag was not seen). For a moving target it also
/// places each pose in {R} with the joints at its capture (JointHistory) and publishes the target
/// filter's state (target_state_t). Mono scenarios use camera 1 alone. Active cameras: a frame is
/// estimated once its two feature messages and its camera-joint reading (camera_joint_state, same
/// seq) are in; the rig is the believed joints at that reading, and the pose published is the
/// hand's, eMo = eMc1(theta_1) c1Mo (pose_t e -> o), the servoed frame.
class EstimatorNode : public Node {
 public:
  EstimatorNode(lcm::LCM& lcm, Channels ch, const Scenario& scenario);
  const char* name() const override { return "estimator"; }
  std::int64_t tick(std::int64_t now_us) override { return now_us + 1000000; }
  std::int64_t poses() const { return poses_; }
  std::int64_t unpaired() const { return unpaired_; }
  /// Stereo poses so far (both cameras used).
  std::int64_t stereoPoses() const { return stereo_poses_; }

 private:
  void onFeatures(int slot, const asv::image_features_t& m, std::int64_t recv);
  /// Estimates the pending frame once all its parts are in.
  void tryEstimate();
  void publishTargetState(const PoseMessage& p, std::int64_t capture_us);
  Scenario sc_;
  StereoPoseEstimator estimator_;
  bool mono_ = sc_.cameras == CameraMode::Mono;
  std::optional<TrackingController> tracker_;  ///< its filter only: the law runs in the controller
  JointHistory joints_;
  std::int64_t no_joints_ = 0;
  struct Pending {
    CameraFeatures f;
    std::int64_t utime;       ///< the camera's stamp (its clock): pairs the two cameras' frames
    std::int64_t capture_us;  ///< the capture on this node's clock: reception - latency_us
  };
  std::optional<Pending> pending_[2];
  SeqFilter frames_[2];
  std::int64_t poses_ = 0, unpaired_ = 0, stereo_poses_ = 0;
  BelievedHeads heads_;  ///< active cameras
};

/// PBVS: acts on the newest pose (never a backlog), commands zero velocity when the pose is older than
/// two camera periods or none arrives, publishes joint_command_t and servo_status_t. A pose's age is
/// its latency_us (the hops before, each on its own clock) plus now - its reception (this node's
/// clock): never its utime against this node's clock. A moving
/// target: the tracking law (servo/tracking.h) on the newest target_state_t, a command every 1 ms
/// and a status with each new state (at least once a camera period). Active cameras: the servoed
/// frame is the hand (pose_t e -> o), and with each pose the gaze law turns each camera towards the
/// tag (camera_joint_command; zero rates when the tag is not seen or the pose is stale).
class ControllerNode : public Node {
 public:
  ControllerNode(lcm::LCM& lcm, Channels ch, const Scenario& scenario);
  const char* name() const override { return "controller"; }
  std::int64_t tick(std::int64_t now_us) override;
  bool converged() const { return converged_; }
  std::int64_t stalePoses() const { return stale_poses_; }

 private:
  /// pose_age_us: the capture's age at this command (-1: no pose), on no clock but this node's.
  void act(std::int64_t now_us, const ServoController::Output& out, std::int64_t pose_utime, std::int64_t pose_age_us, bool status_too = true);
  std::int64_t tickTracking(std::int64_t now_us);
  /// Active cameras: the gaze rates for the pose `p` (zero without a measurement), published.
  void gaze(std::int64_t now_us, const std::optional<PoseMessage>& p);
  Scenario sc_;
  ServoController controller_;
  std::optional<TrackingController> tracker_;
  SeqFilter states_;
  std::int64_t last_state_recv_ = INT64_MIN, last_state_utime_ = 0, last_state_capture_ = 0, last_status_ = 0;
  bool new_state_ = false;
  std::int64_t period_us_;
  std::optional<Eigen::VectorXd> q_;
  std::optional<PoseMessage> pending_;
  std::int64_t pending_recv_ = 0;
  SeqFilter poses_;
  std::int64_t last_action_ = 0, seq_ = 0, stale_poses_ = 0;
  bool converged_ = false;
  // Active cameras: the believed mounts, the readings, the arm's joint rates (its own motion's
  // image motion is fed forward), the newest pose for the gaze (a moving target's arm law acts on
  // target_state_t).
  BelievedHeads heads_;
  Eigen::VectorXd qdot_;
  std::optional<PoseMessage> gaze_pending_;
  std::int64_t gaze_pending_recv_ = 0, last_gaze_ = 0, head_seq_ = 0;
};


/// A node by name (robot, cameras, estimator, controller); throws asv::InputError for another name.
std::unique_ptr<Node> makeNode(const std::string& kind, lcm::LCM& lcm, const Channels& ch, const Scenario& scenario,
                               double robot_rate_hz = 1000.0, bool images = false);

}  // namespace asv::msg
