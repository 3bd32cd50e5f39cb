// SPDX-License-Identifier: GPL-2.0-or-later
// The servo loop's camera and estimator nodes on real frames: the cameras node reads a source (a
// video, images, a device; two for a stereo rig), finds the AprilTags in each frame and publishes
// them as image_features_t stamped with the capture time, replaying files at their own rate; the
// estimator turns those features into the target pose with the footage tracker's own code
// (FootageTracker::trackPoints), so that the loop's poses are those `asv track` gives on the same
// frames. The robot and controller nodes are the simulation's. docs/capture.md.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "capture/frame_source.h"
#include "messaging/node.h"
#include "servo/footage_tracker.h"
#include "vision/stream_finder.h"

namespace asv::msg {

/// The frames a footage cameras node reads: one source, or two paired by capture time.
struct FootageSources {
  std::string source, source2;  ///< frame source specs (openFrameSource); source2 empty: one camera
  std::string target;           ///< an apriltag or aprilgrid target (parseTargetSpec's text)
  double max_skew_s = 0.010;    ///< two sources: frames further apart are not paired
  /// Hold the first frame until a joint_state_t arrives (the loop's arm is up; asv launch).
  bool wait_for_arm = false;
  bool region = true;  ///< search each frame first where the target was (FootageTrackerOptions::region)
};

/// Publishes each frame's AprilTags (image_features_t on features1 / features2, seq = camera 1's
/// frame index; those StreamFinder found, the region's when the target is in it, as asv track finds them) and, with `images`, the frames (image_t), at the capture time of each frame: the
/// first frame at the node's first tick, each later one its source time after it (a file plays at
/// its own rate; a device delivers in real time). finished() once the source is exhausted. With
/// wait_for_arm, the first frame waits for the robot node's first joint state.
class FootageCamerasNode : public Node {
 public:
  /// Throws asv::InputError for a chessboard target (image_features_t carries AprilTag corners) and
  /// as openFrameSource does.
  FootageCamerasNode(lcm::LCM& lcm, Channels ch, const FootageSources& sources, bool images = false);
  const char* name() const override { return "cameras"; }
  std::int64_t tick(std::int64_t now_us) override;
  bool finished() const override { return finished_; }
  int framesPublished() const { return published_; }
  const FrameSource& source(int n) const;
  /// Frames of camera n that found no partner (two sources).
  int unpaired(int n) const { return pairs_ ? pairs_->unpaired(n) : 0; }

 private:
  /// Reads the next frame (or pair) into pending_; false at the end.
  bool readNext();
  void publishPending(std::int64_t stamp_us);
  std::unique_ptr<FrameSource> mono_;
  std::optional<StereoFrameSource> pairs_;
  std::unique_ptr<StreamFinder> finder_[2];  // each camera's stream, searched as asv track searches it
  bool images_ = false;
  std::optional<StereoFrameSource::Pair> pending_;  // second unused with one source
  std::int64_t start_us_ = 0;
  double t0_s_ = 0.0;
  bool started_ = false, finished_ = false, arm_up_ = true;
  int published_ = 0;
};

/// The target pose from the footage cameras node's features: camera 1's alone, or both cameras'
/// with a rig (paired by seq). Publishes pose_t (c1 -> o, seq = the frame's; no pose when the
/// target was not found) and keeps each frame's record (the filtered and predicted poses too).
class FootageEstimatorNode : public Node {
 public:
  /// Throws asv::InputError for a chessboard target.
  FootageEstimatorNode(lcm::LCM& lcm, Channels ch, const TargetSpec& target, const CameraModel& camera,
                       const FootageTrackerOptions& options = {});
  FootageEstimatorNode(lcm::LCM& lcm, Channels ch, const TargetSpec& target, const StereoRig& rig, const FootageTrackerOptions& options = {});
  const char* name() const override { return "estimator"; }
  std::int64_t tick(std::int64_t now_us) override { return now_us + 100000; }
  const std::vector<TrackedFrame>& frames() const { return frames_; }
  /// Frames of one camera whose partner never came (two cameras).
  int unpaired() const { return unpaired_; }

 private:
  struct Pending {
    CameraFeatures f;
    std::int64_t utime = 0, capture_us = 0;
  };
  void subscribeFeatures();
  void onFeatures(int slot, const asv::image_features_t& m, std::int64_t recv);
  void estimate();
  TargetSpec target_;
  FootageTracker tracker_;
  SeqFilter seq_[2];
  std::optional<Pending> pending_[2];
  std::optional<std::int64_t> first_utime_;
  std::vector<TrackedFrame> frames_;
  int unpaired_ = 0;
};

/// What `asv node cameras|estimator` is given to run on footage.
struct FootageNodeRequest {
  FootageSources sources;  ///< the cameras node's frames; sources.target for both nodes
  std::string camera;      ///< the estimator, one camera: its camera file
  std::string rig;         ///< the estimator, two cameras: the rig file (cameras and c2Mc1)
};

/// The cameras or the estimator node on footage. Throws asv::InputError for another kind (the robot
/// and the controller run as in the simulation), a missing source or target, an estimator given
/// both or neither of camera and rig, and as the nodes and the files do.
std::unique_ptr<Node> makeFootageNode(const std::string& kind, lcm::LCM& lcm, const Channels& ch, const FootageNodeRequest& request,
                                      bool images = false);

}  // namespace asv::msg
