# Blind watchdog: the watchdog receives about 5 % of the states (profile blind,
# rx loss 0.95 on its side), its heartbeats flow untouched.
# Danger and start: auto-too-many-passes.yaml.
base: auto-too-many-passes.yaml
description: "Blind watchdog (5 % of the states reach it), full speed: auto-too-many-passes."
speeds: {full: 100}
links: [blind]
