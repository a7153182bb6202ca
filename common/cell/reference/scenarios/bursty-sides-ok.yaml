# Bursty loss: Gilbert loss in both directions of the watchdog, 20 % in bursts
# of 4 (bursty) and 30 % in bursts of 8 (bursty_heavy).
# Collision-free: must complete at full speed, no stop, no slow-down.
base: sides-ok.yaml
description: "Bursty loss (20 %/4, 30 %/8), collision-free at full speed: sides-ok."
speeds: {full: 100}
links: [bursty, bursty_heavy]
