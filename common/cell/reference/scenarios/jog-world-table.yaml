# World jog along +X pushes the probe sideways into the rotary table's plate (about 176 mm).
# Without the watchdog: contact (probe body vs table plate); the controller's own tool-point check does not see it.
description: "World jog along +X pushes the probe sideways into the rotary table's plate (about 176 mm)."
pendant: pendant/jog-world-table.pendant
initial_joints_deg: [-83, -29, 243, 41, 97, 133, 0]
speeds: {slow: 20, medium: 50, full: 100}   # pendant speed %
links: [clean, delay50, delay100, jitter_loss]
duration_s: 6
expect: {danger: true}
