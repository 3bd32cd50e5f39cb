# Stäubli-type 6R arm of Kim, Lee, Shin (2004), Table 1 (docs/math.md §1), with a2 = d4 = 0.625 m.
# Screw axes S_i and points s_o,i are given in the base frame {R} at the zero pose.
# At the zero pose the upper arm points along +z, the forearm along +y; the wrist centre is
# W0 = (0, d4, a2). Joint 6's point (0, 0, a2) lies on axis 6 (the y-line through (0, ., a2)).
#
# Limits: a2 = d4 = 625 mm are the arm and forearm lengths of the Stäubli RX160. The position and
# velocity limits below are the RX160 data-sheet values as we know them (±160, ±137.5, ±150, ±270,
# +120.5/-105, ±270 deg; 200, 200, 255, 315, 360, 870 deg/s), applied about the paper's zero pose,
# which is not Stäubli's zero. Check them against your own arm's manual before using them on
# hardware; they are realistic for an RX-class arm, not certified.
name: staubli_6r
joints:
  - {name: j1, axis: [0, 0, 1], point_m: [0, 0, 0],         position_min_deg: -160,  position_max_deg: 160,   velocity_max_deg_s: 200}
  - {name: j2, axis: [1, 0, 0], point_m: [0, 0, 0],         position_min_deg: -137.5, position_max_deg: 137.5, velocity_max_deg_s: 200}
  - {name: j3, axis: [1, 0, 0], point_m: [0, 0, 0.625],     position_min_deg: -150,  position_max_deg: 150,   velocity_max_deg_s: 255}
  - {name: j4, axis: [0, 1, 0], point_m: [0, 0, 0.625],     position_min_deg: -270,  position_max_deg: 270,   velocity_max_deg_s: 315}
  - {name: j5, axis: [1, 0, 0], point_m: [0, 0.625, 0.625], position_min_deg: -105,  position_max_deg: 120.5, velocity_max_deg_s: 360}
  - {name: j6, axis: [0, 1, 0], point_m: [0, 0, 0.625],     position_min_deg: -270,  position_max_deg: 270,   velocity_max_deg_s: 870}
# Tool frame M = rMe at the zero pose (our choice, docs/math.md §1): origin at W0, z_T along axis 6 (+y),
# x_T = +x_R, y_T = -z_R, i.e. Q_M = (cos 45°, -sin 45°, 0, 0).
tool:
  translation_m: [0, 0.625, 0.625]
  quaternion_wxyz: [0.70710678118654752, -0.70710678118654752, 0, 0]
