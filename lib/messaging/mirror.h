// SPDX-License-Identifier: GPL-2.0-or-later
// An in-process run (runSimulation) mirrored onto LCM: each message the four nodes would publish,
// on their channels, stamped with simulated time (docs/messages.md).
#pragma once

#include <cstdint>
#include <lcm/lcm-cpp.hpp>
#include <string>

#include "messaging/channels.h"
#include "sim/simulation.h"

namespace asv::msg {

/// Mirrors an in-process run (runSimulation) onto LCM, on the nodes' channels, with simulated utimes.
class LcmMirror : public SimulationObserver {
 public:
  LcmMirror(lcm::LCM& lcm, Channels ch, bool images = false) : lcm_(lcm), ch_(std::move(ch)), images_(images) {}
  void jointState(std::int64_t utime, std::int64_t seq, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) override;
  void features(std::int64_t utime, const CameraFeatures& f) override;
  void frame(std::int64_t utime, const StereoCameraSim::Frame& f) override;
  bool wantsImages() const override { return images_; }
  void targetPose(std::int64_t utime, std::int64_t seq, const TargetEstimate& e, const char* parent) override;
  void cameraJoints(std::int64_t utime, std::int64_t seq, const Eigen::VectorXd& reading, const Eigen::VectorXd& rates) override;
  void command(std::int64_t utime, std::int64_t seq, std::int64_t pose_utime, const Eigen::VectorXd& qdot) override;
  void status(std::int64_t utime, std::int64_t seq, const ServoController::Output& out, int iterations) override;
  std::int64_t published() const { return published_; }

 private:
  template <class T>
  void send(const std::string& channel, const T& m) {
    if (lcm_.publish(channel, &m) == 0) ++published_;
  }
  lcm::LCM& lcm_;
  Channels ch_;
  bool images_;
  std::int64_t published_ = 0;
};

}  // namespace asv::msg
