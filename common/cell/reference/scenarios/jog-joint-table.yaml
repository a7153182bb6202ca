# Joint jog of J2 (+) lowers the arm until the probe body lands on the rotary table's plate (about 48 deg of travel).
# Without the watchdog: contact (probe body vs table plate); the controller's own tool-point check does not see it.
description: "Joint jog of J2 (+) lowers the arm until the probe body lands on the rotary table's plate (about 48 deg of travel)."
pendant: pendant/jog-joint-table.pendant
initial_joints_deg: [29, -81, 192, 87, -92, 169, 0]
speeds: {slow: 20, medium: 50, full: 100}   # pendant speed %
links: [clean, delay50, delay100, jitter_loss]
duration_s: 6
expect: {danger: true}
