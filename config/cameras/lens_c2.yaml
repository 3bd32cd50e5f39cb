# Camera 2 of the paper's rig behind a real lens: the same fx, mu and principal point as
# paper_c2.yaml, with a Brown-Conrady distortion (OpenCV's order k1 k2 p1 p2 k3).
fx_px: 1000
mu: 0.98
u0_px: 640
v0_px: 512
width_px: 1280
height_px: 1024
distortion: {model: brown_conrady, coefficients: [-0.12, 0.05, -4.0e-4, 6.0e-4, 0.0]}
