%YAML:1.0
---
image_width: 1920
image_height: 1080
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.4e+03, 0., 9.595e+02, 0., 1.4e+03, 5.395e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 8
   cols: 1
   dt: d
   data: [ 0.1, -0.2, 0.001, 0.002, 0.03, 0.01, -0.02, 0.005 ]
line_time_s: 2.9e-05
exposure_s: 5.0e-04
