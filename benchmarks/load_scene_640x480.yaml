# The load test's dataset (docs/robustness.md): the grid-walk preset seen by a
# 640 x 480 camera, 1000 frames (33 s of walking at 30 Hz).
#   vlcloc_simulate benchmarks/load_scene_640x480.yaml --out /tmp/load1000 --quiet
name: load-640x480
camera:
  image_width: 640
  image_height: 480
  camera_matrix: [480, 0, 319.5, 0, 480, 239.5, 0, 0, 1]
  distortion_coefficients: [0.02, -0.04, 0.0, 0.0, 0.0]
  line_time_s: 6.666666666666667e-05   # 1 / (30 fps * 500 lines)
  readout: rows
  exposure_s: 6.0e-05
trajectory:
  type: walk
  waypoints: [[-1.2, -1.2, 1.2], [2.4, -1.2, 1.6], [2.4, 1.2, 1.0], [-1.2, 1.2, 1.4]]
  speed_mps: 0.8
  max_tilt_deg: 20
  frame_rate_hz: 30
  frames: 1000
