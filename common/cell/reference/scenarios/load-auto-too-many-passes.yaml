# CPU load: two busy processes (CPU spin, nice 0) beside both executables.
# Danger and start: auto-too-many-passes.yaml.
base: auto-too-many-passes.yaml
description: "Two busy processes beside both executables, full speed: auto-too-many-passes."
speeds: {full: 100}
links: [clean]
load: 2
