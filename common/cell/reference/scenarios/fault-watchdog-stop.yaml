# Blunt fault: the watchdog is paused (SIGSTOP) during the jog, then resumed (SIGCONT).
description: "Watchdog SIGSTOPped during a world jog towards the part, resumed 2 s later."
pendant: pendant/jog-world-part.pendant
initial_joints_deg: [10, -115, 245, 21, -72, 91, 0]
speed: 50
faults: [{at_s: 0.8, kind: stop}, {at_s: 2.8, kind: cont}]
duration_s: 6
expect: {danger: true}
