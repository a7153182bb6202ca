controller:
  cycle_ms: 16
  joint_speed_max_deg_s: [100, 100, 100, 100, 100, 100, 50]
heartbeat: {enabled: true, period_ms: 32, late_ms: 100, lost_ms: 300}
native_obstacles:
  - {name: box, kind: box, center_mm: [0, 500, 0], size_mm: [100, 100, 100]}
  - {name: c, kind: cylinder, center_mm: [0, 0, 0], radius_mm: 50, height_mm: 100}
  - {name: s, kind: sphere, center_mm: [1, 2, 3], radius_mm: 5}
  - {name: f, kind: frustum, center_mm: [1, 2, 3], radius_mm: 5, radius_top_mm: 2, height_mm: 9}
link: {publish_every_cycles: 2}
watchdog:
  d_low_mm: 5
  pairs: [{a: probe, b: part, d_low_mm: 20, d_high_mm: 50}]
  horizon: {default_rtt_ms: 50}
planner: {}
