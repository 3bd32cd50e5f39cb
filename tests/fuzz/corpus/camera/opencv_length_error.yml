%YAML:1.0
---
image_width: 640
image_height: 481
camera_matriÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿx: !!opencv-!!opencv-matrix
   rows: 0
   ]ols: 5
   :t dd
   data:  27551531867435e-7435e-01, 9.63, -1.