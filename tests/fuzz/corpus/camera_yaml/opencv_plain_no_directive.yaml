# OpenCV-style keys without the %YAML:1.0 line, plain sequences, 4 coefficients.
image_width: 1280
image_height: 720
camera_matrix: [ 1000.0, 0.0, 639.5,
                 0.0, 1001.0, 359.5,
                 0.0, 0.0, 1.0 ]
distortion_coefficients: [ -0.2, 0.05, 0.001, -0.001 ]
line_time_s: 4.6e-05
