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
   rows: 1
   cols: 5
   dt: d
   data: [ -1.2e-01, 3.5e-02, 1.0e-04, -2.0e-04, 0. ]
line_time_s: 2.962962962962963e-05
readout: rows
exposure_s: 1.0e-04
