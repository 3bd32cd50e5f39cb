# Universal Robots UR5e (6 joints), as a screw chain: the axes and points below are the joints' z
# axes and origins in the base frame {R} at q = 0, from UR's published standard-DH parameters for
# the UR5e (Universal Robots, "DH parameters for calculations of kinematics and dynamics":
# d1 = 0.1625, a2 = -0.425, a3 = -0.3922, d4 = 0.1333, d5 = 0.0997, d6 = 0.0996 m; alpha1 = 90,
# alpha4 = 90, alpha5 = -90 deg).
#
# Limits: position +-360 deg and velocity 180 deg/s on every joint are UR's UR5e technical
# specifications. UR publishes no joint acceleration or jerk limit: the ones below are assumed, set
# to the Panda's tightest published ones (7.5 rad/s^2 and 3750 rad/s^3, its shoulder joint;
# config/robots/panda.yaml), so that a run is judged no more leniently here than on a Panda.
# Also assumed: the velocity loop (first order, 15 ms), the command latency (4 ms: two cycles of
# the 500 Hz RTDE interface) and the encoders' resolution (0.001 deg). A UR clamps what breaks a
# limit (`limits: clamp`) where a Panda stops.
name: ur5e
limits: clamp
command_latency_s: 0.004
encoder_resolution_deg: 0.001
joints:
  - {name: shoulder_pan, axis: [0, 0, 1], point_m: [0, 0, 0], position_min_deg: -360, position_max_deg: 360, velocity_max_deg_s: 180,
     acceleration_max_deg_s2: 429.718346, jerk_max_deg_s3: 214859.173174, velocity_time_constant_s: 0.015}
  - {name: shoulder_lift, axis: [0, -1, 0], point_m: [0, 0, 0.1625], position_min_deg: -360, position_max_deg: 360, velocity_max_deg_s: 180,
     acceleration_max_deg_s2: 429.718346, jerk_max_deg_s3: 214859.173174, velocity_time_constant_s: 0.015}
  - {name: elbow, axis: [0, -1, 0], point_m: [-0.425, 0, 0.1625], position_min_deg: -360, position_max_deg: 360, velocity_max_deg_s: 180,
     acceleration_max_deg_s2: 429.718346, jerk_max_deg_s3: 214859.173174, velocity_time_constant_s: 0.015}
  - {name: wrist_1, axis: [0, -1, 0], point_m: [-0.8172, 0, 0.1625], position_min_deg: -360, position_max_deg: 360, velocity_max_deg_s: 180,
     acceleration_max_deg_s2: 429.718346, jerk_max_deg_s3: 214859.173174, velocity_time_constant_s: 0.015}
  - {name: wrist_2, axis: [0, 0, -1], point_m: [-0.8172, -0.1333, 0.1625], position_min_deg: -360, position_max_deg: 360, velocity_max_deg_s: 180,
     acceleration_max_deg_s2: 429.718346, jerk_max_deg_s3: 214859.173174, velocity_time_constant_s: 0.015}
  - {name: wrist_3, axis: [0, -1, 0], point_m: [-0.8172, -0.1333, 0.0628], position_min_deg: -360, position_max_deg: 360, velocity_max_deg_s: 180,
     acceleration_max_deg_s2: 429.718346, jerk_max_deg_s3: 214859.173174, velocity_time_constant_s: 0.015}
# The tool flange at q = 0: 0.0996 m beyond wrist 3 along its axis (-y), z along -y.
tool:
  translation_m: [-0.8172, -0.2329, 0.0628]
  quaternion_wxyz: [0.70710678118654752, 0.70710678118654752, 0, 0]
