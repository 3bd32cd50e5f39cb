%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.3375649076916204e+02, 0., 3.4212292852113063e+02, 0.,
       5.3374867412352887e+02, 2.3502720401500696e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -2.8927551531867435e-01, 9.6198770755951540e-02,
       1.1031744877475608e-03, -1.1502709776417238e-04, 0. ]
