# Camera 2 of the paper's reference set-up (docs/math.md §6): fx = 1000 px, mu = 0.98, k = -1e-8 px^-2.
fx_px: 1000
mu: 0.98
u0_px: 640
v0_px: 512
k_px2: -1.0e-8
width_px: 1280
height_px: 1024
