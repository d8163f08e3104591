%YAML:1.0
---
# distortion_coefficients absent = no distortion
image_width: 800
image_height: 600
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: f
   data: [ 700., 0., 399.5, 0., 700., 299.5, 0., 0., 1. ]
line_time_s: 5.0e-05
