# A conveyor that starts and stops: 0.2 m/s reached at 2 m/s^2, 1 s moving, 0.5 s still, from 3 s on.
# The rest is config/scenario/conveyor.yaml's: the paper's 6R arm and rig, the tag on the table.
name: stop_and_go
robot: ../robots/staubli_6r.yaml
camera1: ../cameras/paper_c1.yaml
camera2: ../cameras/paper_c2.yaml
eMc1: {translation_mm: [-10.3, 60.3, 135.7], euler_xyz_deg: [-3.2, 1.3, 2.7]}   # true A_TC1
eMc2: {translation_mm: [9.2, -58.3, 131.6],  euler_xyz_deg: [1.1, -2.4, 1.6]}   # true A_TC2
# The controller's rig comes from asv's simulated calibration run (asv calibrate-sim): the arm
# takes 15 views of a 6x6 AprilGrid (40 mm tags) with both cameras, rendered with the TRUE rig and
# 1 gray level of noise; vpPose per image, hand-eye (refined) and eq 18 give eMc1, eMc2, c2Mc1.
# Alternatives: calibration: {rig: FILE} (asv calibrate-sim --output-rig), or
# calibration_error: {rotation_deg: R, translation_mm: T} (a fixed perturbation of the true rig).
calibration:
  target: aprilgrid:6x6:0.04:0.3
  views: 15
  seed: 1
  noise_sigma: 1.0
tag:
  id: 0
  size_m: 0.10
  rMo: {translation_mm: [209.23, 208.37, -664.32], euler_xyz_deg: [0.14, 0.32, -0.45]}
# Start near the paper's reconstruction pose P, offset on every joint.
initial_joints_deg: [-40.1, -12.5, -58.6, 12, -6.9, -25.1]
# Desired: camera 1 0.35 m above the tag, looking straight down, the tag 70 mm off its axis towards
# camera 2 so that both cameras see all of it (stereo pose).
cdMo: {translation_m: [0, -0.07, 0.35], quaternion_wxyz: [0, 1, 0, 0]}
camera_rate_hz: 30
max_steps: 200
supersample: 1
detector_decimate: 2
tracking_settle_s: 2.0
motion_blur: true
target_motion: {type: stop_and_go, start_s: 3.0, direction: [1, 0, 0], speed_m_s: 0.2, acceleration_m_s2: 2.0, move_s: 1.0, stop_s: 0.5}
duration_s: 8
tracking_settle_s: 2.0
