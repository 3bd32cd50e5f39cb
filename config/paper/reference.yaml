# The reference set-up of the paper's section 5 simulation, exactly as docs/math.md §6 fixes it.
# Paths are relative to this file. Rotations are fixed-axis XYZ Euler angles, R = Rz Ry Rx.
robot: ../robots/staubli_6r.yaml
camera1: ../cameras/paper_c1.yaml
camera2: ../cameras/paper_c2.yaml
rMo:  {translation_mm: [209.23, 208.37, -664.32], euler_xyz_deg: [0.14, 0.32, -0.45]}   # A_RW
eMc1: {translation_mm: [-10.3, 60.3, 135.7],     euler_xyz_deg: [-3.2, 1.3, 2.7]}       # A_TC1
eMc2: {translation_mm: [9.2, -58.3, 131.6],      euler_xyz_deg: [1.1, -2.4, 1.6]}       # A_TC2
# Calibration stations (joint angles, deg): each aims z_T at the {W} origin from about 650 mm.
stations_deg:
  - [-66.7, -33.3, -39.6, 14.7, -41.2, -79.8]    # S0
  - [-9.1, -31, -47, -27.6, -35.1, 36.8]         # S1
  - [-36.7, -44, -24.6, -4.6, -56.3, -22.9]      # S2
  - [-101.1, -33.3, -53.4, 44.9, -32.3, -160.3]  # S3
# Reconstruction pose P (deg): the tool at about (209.45, 208.72, -14.46) mm, z_T straight down.
reconstruction_pose_deg: [-45.1, -16.5, -62.6, 0, -10.9, -45.1]
# Planar calibration target: 9 x 9 grid, 50 mm pitch, centred on the {W} origin, z_w = 0.
grid: {rows: 9, cols: 9, pitch_m: 0.05}
# Object: hemisphere about the {W} origin, dome towards +z_W; latitude 0..80 step 10 deg,
# longitude 0..350 step 10 deg, plus the pole: 325 points.
hemisphere: {radius_m: 0.2, latitude_max_deg: 80, latitude_step_deg: 10, longitude_step_deg: 10}
