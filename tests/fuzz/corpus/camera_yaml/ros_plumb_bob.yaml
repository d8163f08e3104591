image_width: 1280
image_height: 720
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [1012.5, 0, 641.25, 0, 1013.75, 362.5, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.31, 0.11, 0.0012, -0.0007, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [1012.5, 0, 641.25, 0, 0, 1013.75, 362.5, 0, 0, 0, 1, 0]
# rolling-shutter keys added for vlcloc
line_time_s: 2.5e-05
readout: rows
exposure_s: 0.0002
