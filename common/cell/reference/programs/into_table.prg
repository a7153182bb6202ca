; Deliberate mistake: a straight line that drives the probe tip down into the rotary table.
; The controller's own tool-point check (native_obstacles in params.yaml) stops it with
; stop_reason native_obstacle before the line ends.
.PROGRAM into_table()
  SPEED 30 ALWAYS
  MOVE TRANS(300, 0, 400, 0, 180, 0)
  MOVES TRANS(300, 0, 200, 0, 180, 0)              ; z = 200 mm is inside the table envelope
.END
