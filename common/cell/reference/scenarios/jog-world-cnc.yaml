# World jog along -Z lowers the probe onto the CNC machine's bed (about 176 mm).
# Without the watchdog: contact (probe body vs CNC bed); the controller's own tool-point check does not see it.
description: "World jog along -Z lowers the probe onto the CNC machine's bed (about 176 mm)."
pendant: pendant/jog-world-cnc.pendant
initial_joints_deg: [80, -33, 114, -33, 96, 137, 0]
speeds: {slow: 20, medium: 50, full: 100}   # pendant speed %
links: [clean, delay50, delay100, jitter_loss]
duration_s: 6
expect: {danger: true}
