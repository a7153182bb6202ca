# Joint jog of J5 (+) bends the wrist until the probe's cable connector hits the robot's own
# fourth link, the forearm (at J5 of about 113 deg, 39 deg of travel). The cell is the
# reference cell with that connector housing on the probe (cells/probe-connector/; the
# reference probe itself stays 10 mm from link 4 by design, docs/reference-data.md).
# Without the watchdog: contact (probe vs link4 (forearm)); the controller's own tool-point check does not see it.
description: "Joint jog of J5 (+) folds the probe's connector onto the robot's own fourth link, the forearm (J5 about 113 deg)."
cell: cells/probe-connector
params: ../params.yaml
pendant: pendant/jog-probe-link4.pendant
initial_joints_deg: [0, -82, 188, 0, 74, 0, 0]
speeds: {slow: 20, medium: 50, full: 100}   # pendant speed %
links: [clean, delay50, delay100, jitter_loss]
duration_s: 6
expect: {danger: true}
