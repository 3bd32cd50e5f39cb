# Franka Emika Panda (7 joints), as a screw chain: the axes and points below are the joints' z axes
# and origins in the base frame {R} at q = 0, from Franka's published modified-DH parameters (FCI
# documentation, "Robot and interface specifications": a = 0, 0, 0, 0.0825, -0.0825, 0, 0.088 m;
# d = 0.333, 0, 0.316, 0, 0.384, 0, 0 m; alpha = 0, -90, 90, 90, -90, 90, 90 deg; flange d = 0.107 m).
# Note that q = 0 is outside joint 4's range: a start pose must be inside it (the "ready" pose is
# 0, -45, 0, -135, 0, 90, 45 deg).
#
# Limits: position, velocity, acceleration and jerk are Franka's published joint limits (FCI
# documentation; the same figures as libfranka's rate_limiting.h, kMaxJointVelocity,
# kMaxJointAcceleration, kMaxJointJerk): q in rad [-2.8973..2.8973, -1.7628..1.7628,
# -2.8973..2.8973, -3.0718..-0.0698, -2.8973..2.8973, -0.0175..3.7525, -2.8973..2.8973]; velocity
# 2.175 rad/s (joints 1-4), 2.61 rad/s (5-7); acceleration 15, 7.5, 10, 12.5, 15, 20, 20 rad/s^2;
# jerk 7500, 3750, 5000, 6250, 7500, 10000, 10000 rad/s^3. Here in degrees, as every robot file is.
# A command that breaks them makes a real Panda stop with a reflex: `limits: abort` reproduces it.
#
# Assumed, not published by Franka: the velocity loop (first order, 10 ms), the command latency
# (2 ms: two cycles of the 1 kHz interface) and the encoders' resolution (0.001 deg).
name: panda
limits: abort
command_latency_s: 0.002
encoder_resolution_deg: 0.001
joints:
  - {name: j1, axis: [0, 0, 1], point_m: [0, 0, 0.333], position_min_deg: -166.003062, position_max_deg: 166.003062, velocity_max_deg_s: 124.61832,
     acceleration_max_deg_s2: 859.436693, jerk_max_deg_s3: 429718.346348, velocity_time_constant_s: 0.01}
  - {name: j2, axis: [0, 1, 0], point_m: [0, 0, 0.333], position_min_deg: -101.001, position_max_deg: 101.001, velocity_max_deg_s: 124.61832,
     acceleration_max_deg_s2: 429.718346, jerk_max_deg_s3: 214859.173174, velocity_time_constant_s: 0.01}
  - {name: j3, axis: [0, 0, 1], point_m: [0, 0, 0.649], position_min_deg: -166.003062, position_max_deg: 166.003062, velocity_max_deg_s: 124.61832,
     acceleration_max_deg_s2: 572.957795, jerk_max_deg_s3: 286478.897565, velocity_time_constant_s: 0.01}
  - {name: j4, axis: [0, -1, 0], point_m: [0.0825, 0, 0.649], position_min_deg: -176.001176, position_max_deg: -3.999245, velocity_max_deg_s: 124.61832,
     acceleration_max_deg_s2: 716.197244, jerk_max_deg_s3: 358098.621957, velocity_time_constant_s: 0.01}
  - {name: j5, axis: [0, 0, 1], point_m: [0, 0, 1.033], position_min_deg: -166.003062, position_max_deg: 166.003062, velocity_max_deg_s: 149.541985,
     acceleration_max_deg_s2: 859.436693, jerk_max_deg_s3: 429718.346348, velocity_time_constant_s: 0.01}
  - {name: j6, axis: [0, -1, 0], point_m: [0, 0, 1.033], position_min_deg: -1.002676, position_max_deg: 215.002413, velocity_max_deg_s: 149.541985,
     acceleration_max_deg_s2: 1145.91559, jerk_max_deg_s3: 572957.795131, velocity_time_constant_s: 0.01}
  - {name: j7, axis: [0, 0, -1], point_m: [0.088, 0, 1.033], position_min_deg: -166.003062, position_max_deg: 166.003062, velocity_max_deg_s: 149.541985,
     acceleration_max_deg_s2: 1145.91559, jerk_max_deg_s3: 572957.795131, velocity_time_constant_s: 0.01}
# The flange at q = 0: 0.107 m beyond joint 7 along its axis, z pointing down (a half turn about x).
tool:
  translation_m: [0.088, 0, 0.926]
  quaternion_wxyz: [0, 1, 0, 0]
