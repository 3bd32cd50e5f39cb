# A figure-8 in the table's plane: 60 mm by 15 mm at 0.8 Hz (up to 0.3 m/s and 1.5 m/s^2 per axis), from 3 s on.
# The rest is config/scenario/conveyor.yaml's: the paper's 6R arm and rig, the tag on the table.
name: figure8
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
target_motion: {type: sine, start_s: 3.0, amplitude_m: [0.06, 0.015, 0], frequency_hz: [0.8, 1.6, 0], phase_deg: [0, 0, 0]}
duration_s: 8
tracking_settle_s: 2.0
