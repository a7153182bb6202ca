# Tool jog along +X (tool frame) pushes the probe into the scanned part (about 140 mm).
# Without the watchdog: contact (probe body vs part); the controller's own tool-point check does not see it.
description: "Tool jog along +X (tool frame) pushes the probe into the scanned part (about 140 mm)."
pendant: pendant/jog-tool-part.pendant
initial_joints_deg: [-1, -39, 145, 4, 46, -8, 0]
speeds: {slow: 20, medium: 50, full: 100}   # pendant speed %
links: [clean, delay50, delay100, jitter_loss]
duration_s: 6
expect: {danger: true}
