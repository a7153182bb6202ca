# AUTO: the layered top scan with a wrong user parameter: 8 passes instead of 3. Pass 6 puts
# the probe's lens into the part (the part is not one of the controller's own obstacles).
description: "Layered top scan with 8 passes instead of 3: the lens walks into the part."
program: programs/scan-top.prg
vars: {passes: 8, pass_step_mm: 20}
speeds: {slow: 20, medium: 60, full: 100}   # program SPEED
links: [clean, delay50, delay100, jitter_loss]
duration_s: 8
expect: {danger: true}
