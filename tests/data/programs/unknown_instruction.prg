; malformed: unknown instruction on line 3
SPEED 50 ALWAYS
MOVE #PPOINT(0, -90, 180, 0, 90, 0)
JUMP home
