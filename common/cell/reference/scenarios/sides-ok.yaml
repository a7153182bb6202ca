# Collision-free: the side scan with the right part size (120 mm) must run to its end at full
# speed, with no e-stop, no speed request and no slow-down.
description: "Side scan with the right part size, at full speed: no stop, no slow-down."
program: programs/scan-sides.prg
vars: {part_size_mm: 120}
speeds: {full: 100}
links: [clean, delay50, delay100, jitter_loss]
duration_s: 8
expect: {danger: false, program_completed: true}
