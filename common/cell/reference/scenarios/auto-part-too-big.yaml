# AUTO: the side scan with a wrong user parameter: part size 400 mm instead of 120 mm. The near
# side of the U comes back to x = 160 mm, where the probe hits the robot's own upper arm.
description: "Side scan with part size 400 mm instead of 120 mm: the probe meets the upper arm."
program: programs/scan-sides.prg
vars: {part_size_mm: 400}
speeds: {slow: 20, medium: 60, full: 100}   # program SPEED
links: [clean, delay50, delay100, jitter_loss]
duration_s: 8
expect: {danger: true}
