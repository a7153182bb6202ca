; Scan of the three part faces seen from the robot, probe pointing down beside the part
; (scenario template, docs/scenarios.md). User parameter: part_size_mm (edge of the cube on
; the table). The probe runs a U around the part at half-width part_size_mm / 2 + 60 mm, at a
; TCP height of 300 mm. Right: 120 mm (the U stays 60 mm outside the part). Wrong: a part size
; far too big pulls the near side of the U back towards the robot, where the probe meets the
; robot's own upper arm.
.PROGRAM scan_sides()
  DELAY 1.5                                             ; the controller's start-up ramp (heartbeats) ends first
  SPEED {{speed_pct}} ALWAYS
  MOVE TRANS(420, 0, 460, 0, 180, 0)                                   ; above the part
  MOVES TRANS(420, {{-(part_size_mm / 2 + 60)}}, 400, 0, 180, 0)        ; out to the -y side
  MOVES TRANS(420, {{-(part_size_mm / 2 + 60)}}, 300, 0, 180, 0)        ; down beside the part
  MOVES TRANS({{420 - (part_size_mm / 2 + 60)}}, {{-(part_size_mm / 2 + 60)}}, 300, 0, 180, 0)
  MOVES TRANS({{420 - (part_size_mm / 2 + 60)}}, {{part_size_mm / 2 + 60}}, 300, 0, 180, 0)  ; face seen from the robot
  MOVES TRANS(420, {{part_size_mm / 2 + 60}}, 300, 0, 180, 0)
  MOVES TRANS(420, {{part_size_mm / 2 + 60}}, 400, 0, 180, 0)          ; up
  MOVE #PPOINT(0, -90, 180, 0, 90, 0, 0)                               ; home
.END
