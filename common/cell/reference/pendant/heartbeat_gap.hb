# Scripted watchdog heartbeats (docs/formats/pendant.md, "Heartbeat script").
# Every 32 ms, with a 200 ms gap at 5 s (late, not lost: slow-down then recovery) and
# heartbeats delayed by 150 ms for 1 s from 9 s.
period 32
gap 5.0 0.2
delay 9.0 1.0 150
