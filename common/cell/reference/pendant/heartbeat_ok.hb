# A healthy watchdog: a heartbeat every 32 ms for the whole run.
period 32
