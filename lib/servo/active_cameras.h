// SPDX-License-Identifier: GPL-2.0-or-later
// Active cameras (docs/active.md): each camera on up to two revolute joints of its own, carried by
// the hand. A joint is a screw of zero pitch in the hand frame {E} at the zero pose, so a camera's
// pose in {E} is eMci(theta) = exp(xi_1 theta_1) exp(xi_2 theta_2) eMci(0) (eq 2, ScrewChain with
// {E} as its base), and the rig c2Mc1(theta) = eMc2(theta_2)^-1 eMc1(theta_1) changes every frame.
// Gaze control turns each camera so that the tag stays centred in it. (What a simulated scenario
// knows of them, its truth and its encoders, is lib/sim/active_scenario.h.)
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "camera/camera_model.h"
#include "geometry/pose.h"
#include "robot/screw_chain.h"

namespace asv {

/// One camera on 0, 1 or 2 revolute joints carried by the hand (0: bolted to it, as a fixed rig).
class CameraMount {
 public:
  explicit CameraMount(const Pose& eMc_zero = Pose(), std::vector<ScrewJoint> joints = {});
  std::size_t dof() const { return chain_ ? chain_->dof() : 0; }
  /// eMc(theta); theta must have dof() finite values (asv::InputError otherwise).
  Pose eMc(const Eigen::VectorXd& theta) const;
  /// 6 x dof: the camera's twist relative to the hand, in the camera frame, per joint rate.
  Jacobian jacobianCamera(const Eigen::VectorXd& theta) const;
  const Pose& zero() const { return zero_; }
  const std::optional<ScrewChain>& chain() const { return chain_; }
  /// The joints (empty for a fixed camera).
  std::vector<ScrewJoint> joints() const { return chain_ ? chain_->joints() : std::vector<ScrewJoint>{}; }

 private:
  Pose zero_;
  std::optional<ScrewChain> chain_;
};

struct GazeOptions {
  double gain_per_s = 6.0;        ///< the centring error decays as exp(-gain t)
  double damping = 1e-4;          ///< damped least squares on the 2 x dof image Jacobian
  bool feedforward = true;        ///< cancel the image motion the hand's own motion causes
};

/// The twist (v, omega) of a frame {c} rigidly carried by the hand, in {c}, from the hand's twist
/// in {E} (ViSP's eJe q_dot): v_c = cRe (v_e + omega_e x eTc), omega_c = cRe omega_e.
Eigen::Matrix<double, 6, 1> handTwistInCamera(const Pose& eMc, const Eigen::Matrix<double, 6, 1>& v_e);

/// The joint rates of one camera that bring the tag's centre `cP` (in the camera frame, m) onto the
/// optical axis: the point's image motion is L (v_hand + J theta_dot) with L the interaction matrix
/// of an image point (normalised coordinates, depth cP.z), J the mount's camera Jacobian and
/// v_hand the camera twist the hand's own motion causes (camera frame; zero without feed-forward);
/// theta_dot makes the error decay at `gain_per_s`, by damped least squares, then scaled uniformly
/// into the velocity limits, a joint at a position limit not driven past it within `dt`.
/// Throws asv::DegenerateError if the point is not in front of the camera.
Eigen::VectorXd gazeRates(const CameraMount& mount, const Eigen::VectorXd& theta, const Eigen::Vector3d& cP,
                          const Eigen::Matrix<double, 6, 1>& v_hand_c, const GazeOptions& options, double dt);

/// One gaze step of a camera, as both the in-process loop and the LCM controller take it: the rates
/// (gazeRates) that centre the target's centre `cP` (in the camera frame at the frame's capture),
/// the camera at `eMc` (believed, at the capture), its joints now at `theta` (believed), the hand
/// moving at `v_e` (its twist in {E}, turned into the camera's by handTwistInCamera). Zero rates
/// when the target is behind the camera: the joints hold.
Eigen::VectorXd gazeStep(const CameraMount& mount, const Pose& eMc, const Eigen::VectorXd& theta, const Eigen::Vector3d& cP,
                         const Eigen::Matrix<double, 6, 1>& v_e, const GazeOptions& options, double dt);

/// Both cameras' joints in one vector (an LCM message, an observer's reading): camera 1's joints
/// first (pan, then tilt), then camera 2's.
struct CameraJointLayout {
  std::size_t n1 = 0, n2 = 0;
  CameraJointLayout() = default;
  CameraJointLayout(std::size_t camera1, std::size_t camera2) : n1(camera1), n2(camera2) {}
  std::size_t dof() const { return n1 + n2; }
  /// Camera `camera`'s (1 or 2) part of a vector of dof() values; asv::InputError for another size.
  Eigen::VectorXd of(const Eigen::VectorXd& all, int camera) const;
  /// Camera 1's and camera 2's values, joined.
  Eigen::VectorXd join(const Eigen::VectorXd& camera1, const Eigen::VectorXd& camera2) const;
};

}  // namespace asv
