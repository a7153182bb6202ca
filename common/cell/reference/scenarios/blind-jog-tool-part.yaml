# Blind watchdog: the watchdog receives about 5 % of the states (profile blind,
# rx loss 0.95 on its side), its heartbeats flow untouched.
# Danger and start: jog-tool-part.yaml.
base: jog-tool-part.yaml
description: "Blind watchdog (5 % of the states reach it), full speed: jog-tool-part."
speeds: {full: 100}
links: [blind]
