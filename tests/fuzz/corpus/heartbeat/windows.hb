# heartbeat script: period, then gaps and delays
period 32
gap 1.0 0.5
delay 2.0 0.3 80
