# CPU load: two busy processes (CPU spin, nice 0) beside both executables.
# Collision-free: must complete at full speed, no stop, no slow-down.
base: scan-ok.yaml
description: "Two busy processes beside both executables, collision-free at full speed: scan-ok."
speeds: {full: 100}
links: [clean, jitter_loss]
load: 2
