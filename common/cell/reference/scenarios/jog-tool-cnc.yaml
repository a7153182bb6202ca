# Tool jog along -X (tool frame) pushes the probe into the CNC machine's bed (about 136 mm).
# Without the watchdog: contact (probe body vs CNC bed); the controller's own tool-point check does not see it.
description: "Tool jog along -X (tool frame) pushes the probe into the CNC machine's bed (about 136 mm)."
pendant: pendant/jog-tool-cnc.pendant
initial_joints_deg: [75, -52, 178, 6, 89, -37, 0]
speeds: {slow: 20, medium: 50, full: 100}   # pendant speed %
links: [clean, delay50, delay100, jitter_loss]
duration_s: 6
expect: {danger: true}
