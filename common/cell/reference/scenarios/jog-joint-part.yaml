# Joint jog of J2 (+) swings the probe down into the scanned part (about 44 deg).
# Without the watchdog: contact (probe body vs part); the controller's own tool-point check does not see it.
description: "Joint jog of J2 (+) swings the probe down into the scanned part (about 44 deg)."
pendant: pendant/jog-joint-part.pendant
initial_joints_deg: [-14, -135, 219, 29, 64, 163, 0]
speeds: {slow: 20, medium: 50, full: 100}   # pendant speed %
links: [clean, delay50, delay100, jitter_loss]
duration_s: 6
expect: {danger: true}
