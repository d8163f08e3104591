%YAML:1.0
---
map_north_deg: 30.0
leds:
  - { id: "L01", position: [ 0.0, 0.0, 3.0 ], radius: 0.075, frequency_hz: 1000.0, duty_cycle: 0.5 }
  - { id: "L02", position: [ 1.2, 0.0, 3.0 ], radius: 0.075, frequency_hz: 1600.0, duty_cycle: 0.3 }
