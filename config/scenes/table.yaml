# A table as the cameras of the default scenario see it (docs/scene.md): eight of ViSP's real
# photographs from data/visp (two rows of four, mirror-tiled beyond), 0.5 mm a photo pixel, lit by
# a light whose gain grows by 1.2 per metre across the table, vignetting lenses, an exposure that
# drifts by 15% over 2.5 s; four other tags lie around the target, one with the target's id (0) at
# half its size. Paths are relative to this file; positions in the target's frame.
photos: [../../data/visp/visp-3.7-franka-eye-to-hand/franka_image-2.png, ../../data/visp/visp-3.7-franka-eye-in-hand/franka_image-3.png,
         ../../data/visp/visp-3.7-franka-eye-to-hand/franka_image-5.png, ../../data/visp/visp-3.7-franka-eye-in-hand/franka_image-6.png,
         ../../data/visp/visp-3.7-franka-eye-in-hand/franka_image-1.png, ../../data/visp/visp-3.7-franka-eye-to-hand/franka_image-7.png,
         ../../data/visp/visp-3.7-franka-eye-in-hand/franka_image-8.png, ../../data/visp/visp-3.7-franka-eye-to-hand/franka_image-4.png]
mosaic_cols: 4
texel_mm: 0.5
mosaic_offset_mm: [40, 25]
gradient_per_m: 1.2
gradient_direction_deg: 30
vignetting: 0.4
exposure_amplitude: 0.15
exposure_period_s: 2.5
distractors:
  - {id: 3, size_m: 0.06, centre_mm: [170, 60], yaw_deg: 20}
  - {id: 7, size_m: 0.08, centre_mm: [-185, -40], yaw_deg: -10}
  - {id: 12, size_m: 0.04, centre_mm: [-60, 170], yaw_deg: 5}
  - {id: 0, size_m: 0.05, centre_mm: [40, 190], yaw_deg: 35}
