controller:
  cycle_ms: 16
watchdogg:
  x: 1
