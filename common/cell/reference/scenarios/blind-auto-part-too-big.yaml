# Blind watchdog: the watchdog receives about 5 % of the states (profile blind,
# rx loss 0.95 on its side), its heartbeats flow untouched.
# Danger and start: auto-part-too-big.yaml.
base: auto-part-too-big.yaml
description: "Blind watchdog (5 % of the states reach it), full speed: auto-part-too-big."
speeds: {full: 100}
links: [blind]
