# Camera 1 of the paper's reference set-up (docs/math.md §6): fx = 800 px, mu = fy/fx = 1.02, k = 2e-8 px^-2.
# The paper measures pixels from the principal point and ignores the image border (occlusion and
# field of view are ignored); the principal point and size here only place it in a ViSP-style image.
fx_px: 800
mu: 1.02
u0_px: 640
v0_px: 512
k_px2: 2.0e-8
width_px: 1280
height_px: 1024
