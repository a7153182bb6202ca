; Default tour of the reference cell (docs/formats/program.md, docs/cell.md).
; The probe looks at the part on the rotary table from above and from the side while the
; table turns the part; joint moves, straight-line moves and table rotations, about 15 s.
; Coordinates: TRANS(x, y, z, yaw, pitch, roll) in mm and degrees, robot base frame
; (= world in the reference cell); pitch 180 points the probe straight down.
.PROGRAM default()
  SPEED 50 ALWAYS
  ACCEL 80, 80
  MOVE TRANS(420, 0, 460, 0, 180, 0)            ; above the part, probe down
  SPEED 20
  MOVES TRANS(420, 0, 390, 0, 180, 0)           ; approach: 50 mm over the part's top
  SPEED 25 ALWAYS
  MOVES TRANS(470, -40, 390, 0, 180, 0)         ; scan lines over the top face
  MOVES TRANS(370, -40, 390, 0, 180, 0)
  MOVES TRANS(370, 40, 390, 0, 180, 0)
  MOVES TRANS(470, 40, 390, 0, 180, 0)
  MOVES TRANS(420, 0, 460, 0, 180, 0)           ; retract straight up
  SPEED 50 ALWAYS
  MOVE TRANS(300, 0, 400, 0, 135, 0, 90)        ; side view at 45 deg, table to 90 deg
  SPEED 25 ALWAYS
  MOVES TRANS(300, -50, 400, 0, 135, 0)         ; side scan line
  MOVES TRANS(300, 50, 400, 0, 135, 0)
  SPEED 40 ALWAYS
  MOVE TRANS(300, 0, 400, 0, 135, 0, 180)       ; turn the part: table only
  SPEED 25 ALWAYS
  MOVES TRANS(300, -50, 400, 0, 135, 0)         ; scan the next face
  MOVES TRANS(300, 50, 400, 0, 135, 0)
  DELAY 0.5
  SPEED 50 ALWAYS
  MOVE #PPOINT(0, -90, 180, 0, 90, 0, 0)        ; home, table back to 0
.END
