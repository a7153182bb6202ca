# Joint jog of J5 (+) bends the wrist until the probe hits the robot's own fourth link, the forearm (about 54 deg).
# Without the watchdog: contact (probe body vs link4 (forearm)); the controller's own tool-point check does not see it.
description: "Joint jog of J5 (+) bends the wrist until the probe hits the robot's own fourth link, the forearm (about 54 deg)."
pendant: pendant/jog-probe-link4.pendant
initial_joints_deg: [0, -82, 188, 0, 74, 0, 0]
speeds: {slow: 20, medium: 50, full: 100}   # pendant speed %
links: [clean, delay50, delay100, jitter_loss]
duration_s: 6
expect: {danger: true}
