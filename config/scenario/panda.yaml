# A Franka Panda with the paper's two cameras on its flange, from its "ready" pose, servoing camera 1
# to 0.35 m above a 0.10 m tag on the table 0.45 m below it. The arm is the plant of
# config/robots/panda.yaml: Franka's published acceleration and jerk limits, a velocity loop, a
# latency, and `limits: abort` (a command that breaks a limit stops the arm, as Franka's reflex
# does). The controller's commands are shaped (command_shaping) so that none does.
name: panda
robot: ../robots/panda.yaml
camera1: ../cameras/paper_c1.yaml
camera2: ../cameras/paper_c2.yaml
eMc1: {translation_mm: [-4.1, 60.2, 50.3], euler_xyz_deg: [-3.2, 1.3, 2.7]}
eMc2: {translation_mm: [3.9, -59.6, 49.2], euler_xyz_deg: [1.1, -2.4, 1.6]}
calibration_error: {rotation_deg: 0.1, translation_mm: 0.5}
tag:
  id: 0
  size_m: 0.10
  rMo: {translation_mm: [300, -20, 90], euler_xyz_deg: [0, 0, -30]}
initial_joints_deg: [0, -45, 0, -135, 0, 90, 45]   # Franka's ready pose
cdMo: {translation_m: [0, -0.07, 0.35], quaternion_wxyz: [0, 1, 0, 0]}
command_shaping: true
camera_rate_hz: 30
max_steps: 300
render:
  supersample: 1
  noise_sigma: 1.0
  detector_decimate: 2
