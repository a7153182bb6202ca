; Pick-and-place style cycle at full program speed: joint moves between taught points.
.PROGRAM fast_cycle()
  SPEED 100 ALWAYS
  ACCEL 100, 100
  MOVE #PPOINT(0, -80, 172, 0, 88, 0)            ; above the part
  MOVE #PPOINT(-60, -70, 160, 0, 90, -60)        ; over the work table side
  MOVE #PPOINT(0, -80, 172, 0, 88, 0)
  MOVE #PPOINT(45, -75, 165, 0, 80, 45)          ; towards the CNC side (outside its envelope)
  MOVE #PPOINT(0, -90, 180, 0, 90, 0)            ; home
.END
