# Tool jog along -Y (tool frame) runs the wrist into the work table's top (about 126 mm).
# Without the watchdog: contact (wrist housing vs work table top); the controller's own tool-point check does not see it.
description: "Tool jog along -Y (tool frame) runs the wrist into the work table's top (about 126 mm)."
pendant: pendant/jog-tool-worktable.pendant
initial_joints_deg: [-76, -26, 192, 77, -103, 166, 0]
speeds: {slow: 20, medium: 50, full: 100}   # pendant speed %
links: [clean, delay50, delay100, jitter_loss]
duration_s: 6
expect: {danger: true}
