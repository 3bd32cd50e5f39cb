# A rig with no baseline: well-formed, every point unsolvable (docs/reliability.md).
camera1: {fx_px: 800, mu: 1, u0_px: 640, v0_px: 512, width_px: 1280, height_px: 1024}
camera2: {fx_px: 800, mu: 1, u0_px: 640, v0_px: 512, width_px: 1280, height_px: 1024}
c2Mc1: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}
