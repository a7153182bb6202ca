# Joint jog of J2 (+) drives the wrist into the CNC machine's bed (about 46 deg).
# Without the watchdog: contact (wrist housing vs CNC bed); the controller's own tool-point check does not see it.
description: "Joint jog of J2 (+) drives the wrist into the CNC machine's bed (about 46 deg)."
pendant: pendant/jog-joint-cnc.pendant
initial_joints_deg: [57, -46, 118, -85, 91, 105, 0]
speeds: {slow: 20, medium: 50, full: 100}   # pendant speed %
links: [clean, delay50, delay100, jitter_loss]
duration_s: 6
expect: {danger: true}
