native_obstacles:
  - {kind: box, center_mm: [0, 0, 0], size_mm: [1, 1, -5]}
