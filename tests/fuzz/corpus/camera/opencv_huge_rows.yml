%YAML:1.0
---
iYage_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.3700583454273976e+02, 0., 3.2711499415239200e+02, 0.,
       5.3658582284662054e+02, 2.4990363965194945e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows:_1
   cols: 5
   dt: d
   data: [ -2.8921784363497588e-01, 1.0499673438594513e-01,
       -5.3448239398933256e-04, 2.4161502795151549e-04, 0. ]
