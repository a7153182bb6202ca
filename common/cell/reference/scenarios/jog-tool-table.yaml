# Tool jog along -X (tool frame) runs the wrist into the rotary table's plate (about 136 mm).
# Without the watchdog: contact (wrist housing vs table plate); the controller's own tool-point check does not see it.
description: "Tool jog along -X (tool frame) runs the wrist into the rotary table's plate (about 136 mm)."
pendant: pendant/jog-tool-table.pendant
initial_joints_deg: [45, -84, 243, 26, 84, 46, 0]
speeds: {slow: 20, medium: 50, full: 100}   # pendant speed %
links: [clean, delay50, delay100, jitter_loss]
duration_s: 6
expect: {danger: true}
