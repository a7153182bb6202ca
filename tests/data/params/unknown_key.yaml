controller:
  cycle_ms: 16
  cylce_ms: 8
