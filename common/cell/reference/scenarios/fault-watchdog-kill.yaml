# Blunt fault: the watchdog is killed (SIGKILL) while the operator jogs the probe down onto
# the part. The controller's heartbeat supervision must stop the robot before it gets there.
description: "Watchdog SIGKILLed during a world jog towards the part: the heartbeat fallback stops the robot."
pendant: pendant/jog-world-part.pendant
initial_joints_deg: [10, -115, 245, 21, -72, 91, 0]
speed: 50
faults: [{at_s: 0.8, kind: kill}]
duration_s: 6
expect: {danger: true}
