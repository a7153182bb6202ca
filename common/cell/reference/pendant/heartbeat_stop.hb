# The watchdog stops sending at 4 s (as if killed): slow-down, then a controlled stop.
period 32
stop 4.0
