# Joint jog of J2 (+) drives the wrist down onto the work table's top (about 37 deg).
# Without the watchdog: contact (wrist housing vs work table top); the controller's own tool-point check does not see it.
description: "Joint jog of J2 (+) drives the wrist down onto the work table's top (about 37 deg)."
pendant: pendant/jog-joint-worktable.pendant
initial_joints_deg: [-79, -46, 156, -72, 108, -87, 0]
speeds: {slow: 20, medium: 50, full: 100}   # pendant speed %
links: [clean, delay50, delay100, jitter_loss]
duration_s: 6
expect: {danger: true}
