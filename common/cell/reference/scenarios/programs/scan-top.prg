; Layered top scan of the part on the rotary table (scenario template, docs/scenarios.md).
; User parameters: passes, pass_step_mm. Pass k sweeps the probe (pointing down) across the
; part's top face, pass_step_mm lower than pass k-1, starting with the TCP 50 mm over the top
; (the lens 95 mm over it). Right: 3 passes of 20 mm (lowest lens height 55 mm over the part).
; Wrong: too many passes walk the lens into the part.
.PROGRAM scan_top()
  DELAY 1.5                                             ; the controller's start-up ramp (heartbeats) ends first
  SPEED {{speed_pct}} ALWAYS
  MOVE TRANS(420, 0, 460, 0, 180, 0)                    ; above the part, probe down
{{#for k in 0..passes}}
  MOVES TRANS({{360 + 120 * (k % 2)}}, 0, {{390 - k * pass_step_mm}}, 0, 180, 0)   ; pass {{k + 1}}: down
  MOVES TRANS({{480 - 120 * (k % 2)}}, 0, {{390 - k * pass_step_mm}}, 0, 180, 0)   ; sweep across the top
{{/for}}
  MOVES TRANS(420, 0, 460, 0, 180, 0)                   ; retract straight up
  MOVE #PPOINT(0, -90, 180, 0, 90, 0, 0)                ; home
.END
