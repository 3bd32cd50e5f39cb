# Camera 1 of the paper's rig behind a real lens: the same fx, mu and principal point as
# paper_c1.yaml, with the Brown-Conrady distortion of a common 6 mm lens (OpenCV's order k1 k2 p1 p2 k3).
fx_px: 800
mu: 1.02
u0_px: 640
v0_px: 512
width_px: 1280
height_px: 1024
distortion: {model: brown_conrady, coefficients: [-0.08, 0.02, 5.0e-4, -3.0e-4, 0.0]}
