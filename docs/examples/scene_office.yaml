# A scene for vlcloc_simulate (docs/simulator.md): a walk under a 2 x 3 lamp grid
# in an office with a skylight and a steady desk lamp, a phone-like camera.
#   vlcloc_simulate docs/examples/scene_office.yaml --out /tmp/office --seed 7
name: office-walk
camera:
  image_width: 1920
  image_height: 1080
  camera_matrix: [1400, 0, 959.5, 0, 1400, 539.5, 0, 0, 1]
  distortion_coefficients: [0.06, -0.12, 0.0, 0.0, 0.04]
  line_time_s: 2.962962962962963e-05   # 1 / (30 fps * 1125 lines)
  readout: rows
  exposure_s: 6.0e-05
map_north_deg: 30.0
leds:
  - { id: "A1", position: [-1.2, -0.6, 2.9], radius: 0.075, frequency_hz: 1500.0, duty_cycle: 0.30 }
  - { id: "A2", position: [ 0.0, -0.6, 2.9], radius: 0.075, frequency_hz: 1790.0, duty_cycle: 0.55 }
  - { id: "A3", position: [ 1.2, -0.6, 2.9], radius: 0.075, frequency_hz: 2130.0, duty_cycle: 0.40 }
  - { id: "B1", position: [-1.2,  0.6, 2.9], radius: 0.075, frequency_hz: 2540.0, duty_cycle: 0.65 }
  - { id: "B2", position: [ 0.0,  0.6, 2.9], radius: 0.075, frequency_hz: 3020.0, duty_cycle: 0.35 }
  - { id: "B3", position: [ 1.2,  0.6, 2.9], radius: 0.075, frequency_hz: 3600.0, duty_cycle: 0.50 }
trajectory:
  type: walk                 # or: static, with poses: [{position, yaw_deg, tilt_deg, tilt_axis_deg} | {position, q_wxyz}]
  waypoints: [[-1.2, -0.3, 1.2], [1.2, -0.3, 1.5], [1.2, 0.3, 1.1], [-1.2, 0.3, 1.4]]
  speed_mps: 0.7
  max_tilt_deg: 20
  sway_period_s: 1.1
  frame_rate_hz: 30
  frames: 60
imu:
  enabled: true
  rate_hz: 100
  gravity_sigma_deg: 0.3
  yaw_sigma_deg: 3.0
  correlation_time_s: 5.0
  white_fraction: 0.2
render:
  bit_depth: 8
  channels: 1
  supersample: 4
  lamp_brightness: 0.85
  ambient: 0.05
  blur_sigma_px: 0.8
  read_noise: 0.003
  full_well_electrons: 8000
  gain: 1.0
distractors:
  - { kind: window, position: [0.0, 1.6, 2.9], size_m: [1.0, 0.4], yaw_deg: 0, brightness: 1.0 }
  - { kind: unmodulated_lamp, position: [0.6, 0.0, 2.9], radius_m: 0.05, brightness: 0.8 }
  - { kind: reflection, position: [0.2, -0.45, 2.9], radius_m: 0.07, brightness: 0.3, source_lamp: A2, blur_sigma_px: 2.0 }
