# CPU load: two busy processes (CPU spin, nice 0) beside both executables.
# Danger and start: jog-tool-part.yaml.
base: jog-tool-part.yaml
description: "Two busy processes beside both executables, full speed: jog-tool-part."
speeds: {full: 100}
links: [clean]
load: 2
