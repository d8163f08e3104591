map_north_deg: -12.5
leds:
  - id: L01
    position: [0.0, 0.0, 3.0]
    radius: 0.075
    frequency_hz: 1000.0
    duty_cycle: 0.5
  - id: "L02"
    position: [1.2, -0.4, 2.95]
    radius: 0.1
    frequency_hz: 2500
    duty_cycle: 0.25
