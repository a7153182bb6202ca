# Blind watchdog: the watchdog receives about 5 % of the states (profile blind,
# rx loss 0.95 on its side), its heartbeats flow untouched.
# Danger and start: jog-world-table.yaml.
base: jog-world-table.yaml
description: "Blind watchdog (5 % of the states reach it), full speed: jog-world-table."
speeds: {full: 100}
links: [blind]
