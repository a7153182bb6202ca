# CPU load: two busy processes (CPU spin, nice 0) beside both executables.
# Danger and start: jog-world-part.yaml.
base: jog-world-part.yaml
description: "Two busy processes beside both executables, full speed: jog-world-part."
speeds: {full: 100}
links: [clean]
load: 2
