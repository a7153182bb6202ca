controller:
  cycle_ms: 16
  linear_speed: [1, 2
