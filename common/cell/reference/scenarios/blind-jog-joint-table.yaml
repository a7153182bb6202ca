# Blind watchdog: the watchdog receives about 5 % of the states (profile blind,
# rx loss 0.95 on its side), its heartbeats flow untouched.
# Danger and start: jog-joint-table.yaml.
base: jog-joint-table.yaml
description: "Blind watchdog (5 % of the states reach it), full speed: jog-joint-table."
speeds: {full: 100}
links: [blind]
