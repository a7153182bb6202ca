# CPU load: two busy processes (CPU spin, nice 0) beside both executables.
# Danger and start: jog-joint-table.yaml.
base: jog-joint-table.yaml
description: "Two busy processes beside both executables, full speed: jog-joint-table."
speeds: {full: 100}
links: [clean]
load: 2
