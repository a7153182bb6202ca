# CPU load: two busy processes (CPU spin, nice 0) beside both executables.
# Danger and start: jog-tool-table.yaml.
base: jog-tool-table.yaml
description: "Two busy processes beside both executables, full speed: jog-tool-table."
speeds: {full: 100}
links: [clean]
load: 2
