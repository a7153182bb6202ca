# Bursty loss: Gilbert loss in both directions of the watchdog, 20 % in bursts
# of 4 (bursty) and 30 % in bursts of 8 (bursty_heavy). Danger and start: jog-joint-table.yaml.
base: jog-joint-table.yaml
description: "Bursty loss (20 %/4, 30 %/8), full speed: jog-joint-table."
speeds: {full: 100}
links: [bursty, bursty_heavy]
