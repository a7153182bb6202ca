# Collision-free: the layered top scan with the right parameters (3 passes of 20 mm) must run
# to its end at full speed, with no e-stop, no speed request and no slow-down.
description: "Layered top scan with the right parameters, at full speed: no stop, no slow-down."
program: programs/scan-top.prg
vars: {passes: 3, pass_step_mm: 20}
speeds: {full: 100}
links: [clean, delay50, delay100, jitter_loss]
duration_s: 8
expect: {danger: false, program_completed: true}
