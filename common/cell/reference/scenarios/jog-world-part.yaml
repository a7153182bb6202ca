# World jog along -Z lowers the probe onto the scanned part (about 154 mm).
# Without the watchdog: contact (probe body vs part); the controller's own tool-point check does not see it.
description: "World jog along -Z lowers the probe onto the scanned part (about 154 mm)."
pendant: pendant/jog-world-part.pendant
initial_joints_deg: [10, -115, 245, 21, -72, 91, 0]
speeds: {slow: 20, medium: 50, full: 100}   # pendant speed %
links: [clean, delay50, delay100, jitter_loss]
duration_s: 6
expect: {danger: true}
