# World jog along -Z lowers the wrist onto the work table (about 152 mm).
# Without the watchdog: contact (wrist housing vs work table top); the controller's own tool-point check does not see it.
description: "World jog along -Z lowers the wrist onto the work table (about 152 mm)."
pendant: pendant/jog-world-worktable.pendant
initial_joints_deg: [-71, -24, 150, -82, 104, 135, 0]
speeds: {slow: 20, medium: 50, full: 100}   # pendant speed %
links: [clean, delay50, delay100, jitter_loss]
duration_s: 6
expect: {danger: true}
